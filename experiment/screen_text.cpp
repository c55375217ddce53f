#include "experiment/screen_text.h"

#include "stimuli/input_file.h"

namespace plm::experiment {

namespace {

// Adds `c` to the last run when it has the same weight, else starts a run.
void append(std::vector<TextRun>& runs, const std::string& s, bool bold) {
  if (s.empty()) return;
  if (!runs.empty() && runs.back().bold == bold) runs.back().text += s;
  else runs.push_back({s, bold});
}

TextLine parse_line(std::string_view line) {
  TextLine out;
  bool bold = false;
  if (line.substr(0, 3) == "## ") {
    out.size = kSubheadingSize, bold = true, line.remove_prefix(3);
  } else if (line.substr(0, 2) == "# ") {
    out.size = kHeadingSize, bold = true, line.remove_prefix(2);
  } else if (line.substr(0, 2) == "\\#") {
    append(out.runs, "#", false);
    line.remove_prefix(2);
  }
  std::string pending;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '\\' && i + 1 < line.size() && (line[i + 1] == '*' || line[i + 1] == '#')) {
      pending += line[++i];
    } else if (c == '*' && i + 1 < line.size() && line[i + 1] == '*' &&
               (bold != (out.size > 1.0) || line.find("**", i + 2) != std::string_view::npos)) {
      // "**" toggles bold when it closes an open mark or a closing one follows.
      append(out.runs, pending, bold);
      pending.clear();
      bold = !bold;
      ++i;
    } else if (c == '\t') {
      pending += "    ";
    } else {
      pending += c;
    }
  }
  append(out.runs, pending, bold);
  return out;
}

using Word = std::vector<TextRun>;

// The line's words (split at spaces, across runs), in order.
std::vector<Word> words_of(const TextLine& line) {
  std::vector<Word> words(1);
  for (const auto& r : line.runs) {
    size_t start = 0;
    while (start <= r.text.size()) {
      const size_t sp = r.text.find(' ', start);
      const std::string piece = r.text.substr(start, sp == std::string::npos ? std::string::npos : sp - start);
      append(words.back(), piece, r.bold);
      if (sp == std::string::npos) break;
      words.emplace_back();
      start = sp + 1;
    }
  }
  return words;
}

}  // namespace

std::vector<TextLine> parse_markup(const std::string& text) {
  std::vector<TextLine> lines;
  size_t start = 0;
  while (true) {
    const size_t nl = text.find('\n', start);
    lines.push_back(parse_line(std::string_view(text).substr(start, nl == std::string::npos ? std::string::npos : nl - start)));
    if (nl == std::string::npos) break;
    start = nl + 1;
  }
  return lines;
}

std::string plain_text(const TextLine& line) {
  std::string s;
  for (const auto& r : line.runs) s += r.text;
  return s;
}

std::vector<TextLine> wrap_lines(const std::vector<TextLine>& lines, double max_width,
                                 const std::function<double(const std::string&, bool, double)>& width) {
  auto line_width = [&](const TextLine& l) {
    double w = 0;
    for (const auto& r : l.runs) w += width(r.text, r.bold, l.size);
    return w;
  };
  std::vector<TextLine> out;
  for (const auto& line : lines) {
    if (line.runs.empty() || line_width(line) <= max_width) {
      out.push_back(line);
      continue;
    }
    TextLine current;
    current.size = line.size;
    for (const Word& w : words_of(line)) {
      TextLine candidate = current;
      if (!candidate.runs.empty()) append(candidate.runs, " ", candidate.runs.back().bold);
      for (const auto& r : w) append(candidate.runs, r.text, r.bold);
      if (!current.runs.empty() && line_width(candidate) > max_width) {
        out.push_back(current);
        current.runs = w;
      } else {
        current = candidate;
      }
    }
    out.push_back(current);
  }
  return out;
}

size_t first_invalid_utf8(std::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto b = static_cast<unsigned char>(s[i]);
    if (b < 0x80) {
      ++i;
      continue;
    }
    int n = 0;
    char32_t cp = 0, min = 0;
    if ((b & 0xE0) == 0xC0) n = 1, cp = b & 0x1F, min = 0x80;
    else if ((b & 0xF0) == 0xE0) n = 2, cp = b & 0x0F, min = 0x800;
    else if ((b & 0xF8) == 0xF0) n = 3, cp = b & 0x07, min = 0x10000;
    else return i;
    if (i + size_t(n) >= s.size()) return i;  // truncated at the end
    for (int k = 1; k <= n; ++k) {
      const auto c = static_cast<unsigned char>(s[i + size_t(k)]);
      if ((c & 0xC0) != 0x80) return i;
      cp = (cp << 6) | (c & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return i;
    i += size_t(n) + 1;
  }
  return std::string::npos;
}

std::u32string decode_utf8(std::string_view s) {
  std::u32string out;
  size_t i = 0;
  while (i < s.size()) {
    const size_t bad = first_invalid_utf8(s.substr(i, 4));
    const auto b = static_cast<unsigned char>(s[i]);
    const int n = b < 0x80 ? 0 : (b & 0xE0) == 0xC0 ? 1 : (b & 0xF0) == 0xE0 ? 2 : (b & 0xF8) == 0xF0 ? 3 : -1;
    if (n < 0 || bad == 0) {
      out.push_back(U'\uFFFD');
      ++i;
      continue;
    }
    char32_t cp = n == 0 ? b : n == 1 ? (b & 0x1F) : n == 2 ? (b & 0x0F) : (b & 0x07);
    for (int k = 1; k <= n; ++k) cp = (cp << 6) | (static_cast<unsigned char>(s[i + size_t(k)]) & 0x3F);
    out.push_back(cp);
    i += size_t(n) + 1;
  }
  return out;
}

std::string encode_utf8(char32_t c) {
  std::string s;
  if (c < 0x80) {
    s += char(c);
  } else if (c < 0x800) {
    s += char(0xC0 | (c >> 6)), s += char(0x80 | (c & 0x3F));
  } else if (c < 0x10000) {
    if (c >= 0xD800 && c <= 0xDFFF) return encode_utf8(U'\uFFFD');
    s += char(0xE0 | (c >> 12)), s += char(0x80 | ((c >> 6) & 0x3F)), s += char(0x80 | (c & 0x3F));
  } else if (c <= 0x10FFFF) {
    s += char(0xF0 | (c >> 18)), s += char(0x80 | ((c >> 12) & 0x3F)), s += char(0x80 | ((c >> 6) & 0x3F)),
        s += char(0x80 | (c & 0x3F));
  } else {
    return encode_utf8(U'\uFFFD');
  }
  return s;
}

std::string encode_utf8(std::u32string_view text) {
  std::string s;
  for (char32_t c : text) s += encode_utf8(c);
  return s;
}

Result<std::string> read_screen_text(const std::string& path) {
  auto data = read_input_file(path, "text file", size_t(1) << 20);
  if (!data) return data.error();
  std::string text = std::move(*data);
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
  const size_t bad = first_invalid_utf8(text);
  auto place = [&](size_t at) {
    size_t line = 1, line_start = 0;
    for (size_t i = 0; i < at; ++i)
      if (text[i] == '\n') ++line, line_start = i + 1;
    return "line " + std::to_string(line) + ", byte " + std::to_string(at - line_start + 1);
  };
  if (bad != std::string::npos)
    return InputError{path, place(bad), "not valid UTF-8 (byte 0x" + [&] {
                        static const char* hex = "0123456789abcdef";
                        const auto b = static_cast<unsigned char>(text[bad]);
                        return std::string{hex[b >> 4], hex[b & 15]};
                      }() + "); save the file as UTF-8"};
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') continue;
    if (c == '\r') {
      out += '\n';
      continue;
    }
    if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7F)
      return InputError{path, place(i), "control character " + printable(std::string(1, char(c))) +
                                            " in a screen text"};
    out += char(c);
  }
  // A file's final line break is not an empty line on screen.
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

std::string replace_placeholders(const std::string& text, const std::map<std::string, std::string>& values) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size();) {
    if (text[i] == '{') {
      const size_t close = text.find('}', i + 1);
      if (close != std::string::npos) {
        auto it = values.find(text.substr(i + 1, close - i - 1));
        if (it != values.end()) {
          out += it->second;
          i = close + 1;
          continue;
        }
      }
    }
    out += text[i++];
  }
  return out;
}

}  // namespace plm::experiment
