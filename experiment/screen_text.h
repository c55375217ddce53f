#pragma once
// The texts of the study's screens (instructions, practice explanation,
// breaks, the end / debrief screen, the participant form), without OpenGL:
// reading them from UTF-8 files, their few markup marks, placeholders, and
// line wrapping for a given width. The window draws them with
// experiment/gl/text_renderer.h (docs/plm-experiment.md, "Screen texts").
//
// Markup, one line at a time (line breaks are kept as written):
//   "# Title"     a heading: 1.5 x the text size, bold
//   "## Title"    a subheading: 1.2 x, bold
//   "**bold**"    bold within a line (an unclosed "**" is shown as written)
//   "\*", "\#"    a literal '*' or '#' (so a line may begin with "# " as text)
// Everything else is plain text; empty lines are kept as vertical space.
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "stimuli/result.h"

namespace plm::experiment {

// A stretch of one line in one weight.
struct TextRun {
  std::string text;  // UTF-8
  bool bold = false;
  bool operator==(const TextRun&) const = default;
};

struct TextLine {
  std::vector<TextRun> runs;  // empty: an empty line
  double size = 1.0;          // relative to the screen's text size (headings are larger)
  bool operator==(const TextLine&) const = default;
};

constexpr double kHeadingSize = 1.5, kSubheadingSize = 1.2;

// Splits `text` at '\n' and applies the markup above.
std::vector<TextLine> parse_markup(const std::string& text);

// The line's text without markup.
std::string plain_text(const TextLine& line);

// Breaks lines wider than `max_width` at spaces (a word wider than the width
// stays whole on its own line). `width(run_text, bold, size)` measures a run
// in the caller's units; the wrapped parts keep the line's size.
std::vector<TextLine> wrap_lines(const std::vector<TextLine>& lines, double max_width,
                                 const std::function<double(const std::string&, bool, double)>& width);

// Byte offset of the first byte that is not part of a valid UTF-8 sequence
// (overlong forms, surrogates and code points above U+10FFFF are invalid),
// or std::string::npos when `text` is valid UTF-8.
size_t first_invalid_utf8(std::string_view text);

// UTF-8 <-> code points (the form edits text one character at a time).
// decode_utf8 assumes valid UTF-8 (invalid bytes become U+FFFD).
std::u32string decode_utf8(std::string_view text);
std::string encode_utf8(std::u32string_view text);
std::string encode_utf8(char32_t c);

// Reads a screen text file: UTF-8 (a byte-order mark is dropped, CR LF
// becomes LF), at most 64 KiB. Errors name the file: missing, not a regular
// file, too large, not valid UTF-8 ("line 3, byte 17: not valid UTF-8"),
// or holding a control character other than tab and line breaks.
Result<std::string> read_screen_text(const std::string& path);

// `text` with each "{name}" of `values` replaced; other braces stay.
std::string replace_placeholders(const std::string& text, const std::map<std::string, std::string>& values);

}  // namespace plm::experiment
