#pragma once
// Reading a figure's SVG back as XML (Python's xml.etree, through
// tests/plot/svg_text.py): whether it parses, and the text of its <text> elements.
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace plm::testing {

// The texts of the SVG at `path`, or nullopt when it is not a well-formed SVG document.
inline std::optional<std::vector<std::string>> svg_texts(const std::string& path) {
  const std::string cmd = std::string("'") + PLM_PYTHON3 + "' '" + PLM_SVG_TEXT + "' '" + path + "' 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return std::nullopt;
  std::vector<std::string> texts;
  std::string line;
  for (int c; (c = std::fgetc(p)) != EOF;) {
    if (c == '\n') texts.push_back(line), line.clear();
    else line += static_cast<char>(c);
  }
  if (pclose(p) != 0) return std::nullopt;
  return texts;
}

inline bool contains(const std::vector<std::string>& texts, const std::string& s) {
  for (const auto& t : texts)
    if (t == s) return true;
  return false;
}

}  // namespace plm::testing
