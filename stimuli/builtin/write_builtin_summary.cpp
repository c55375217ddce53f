// Build step: writes the C++ definition of a built-in set's summary
// (builtin_summary.h) from the procedural generator, so the program that
// reads it never drifts from the frames it would generate.
// Usage: write_builtin_summary SET OUT.inc
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "stimuli/procedural_walker.h"
#include "stimuli/stimulus_set.h"

namespace {

// A C++ string literal; octal escapes (three digits) for anything unusual.
std::string literal(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += char(c);
    } else if (c < 0x20 || c > 0x7e) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\%03o", c);
      out += buf;
    } else {
      out += char(c);
    }
  }
  return out + "\"";
}

// %.17g reads back as the same double.
std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string definition(const std::string& function, const plm::StimulusSetSummary& s) {
  std::ostringstream o;
  o << "// Generated at build time by write_builtin_summary from the procedural\n"
       "// generator; do not edit.\n"
    << "StimulusSetSummary " << function << "() {\n  StimulusSetSummary s;\n"
    << "  s.name = " << literal(s.name) << ";\n  s.style_names = {";
  for (size_t k = 0; k < s.style_names.size(); ++k) o << (k ? ", " : "") << literal(s.style_names[k]);
  o << "};\n";
  for (const auto& w : s.walkers) {
    o << "  s.walkers.push_back({" << literal(w.id) << ", " << literal(w.label) << ", {";
    for (size_t k = 0; k < w.style.size(); ++k) o << (k ? ", " : "") << number(w.style[k]);
    o << "}});\n";
  }
  o << "  s.hash = " << literal(s.hash) << ";\n"
    << "  s.walker_metadata = " << literal(s.walker_metadata) << ";\n  return s;\n}\n";
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: write_builtin_summary SET OUT.inc\n";
    return 2;
  }
  const std::string name = argv[1], path = argv[2];
  auto set = plm::builtin_stimulus_set(name);
  if (!set) {
    std::cerr << "write_builtin_summary: " << set.error().to_string() << "\n";
    return 2;
  }
  const std::string text = definition("baked_" + name, plm::summarize(*set));
  // Written whole or not at all: a half-written file must not compile.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out.flush()) {
      std::cerr << "write_builtin_summary: " << tmp << ": cannot write\n";
      return 1;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::cerr << "write_builtin_summary: " << path << ": cannot write\n";
    return 1;
  }
  return 0;
}
