#include "stimuli/input_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace plm {

namespace {

// Length of the well-formed UTF-8 sequence at p (0 if none), so messages keep
// names in any script but never echo stray bytes.
size_t utf8_length(std::string_view w, size_t p) {
  const auto b = static_cast<unsigned char>(w[p]);
  const size_t n = b >= 0xC2 && b <= 0xDF ? 2 : b >= 0xE0 && b <= 0xEF ? 3 : b >= 0xF0 && b <= 0xF4 ? 4 : 0;
  if (n == 0 || p + n > w.size()) return 0;
  for (size_t k = 1; k < n; ++k)
    if ((static_cast<unsigned char>(w[p + k]) & 0xC0) != 0x80) return 0;
  return n;
}

}  // namespace

std::string printable(std::string_view w) {
  static const char* hex = "0123456789abcdef";
  std::string s;
  for (size_t p = 0; p < w.size();) {
    const auto b = static_cast<unsigned char>(w[p]);
    if (b >= 0x20 && b < 0x7F) { s += w[p++]; continue; }
    if (const size_t n = b >= 0x80 ? utf8_length(w, p) : 0) { s.append(w.substr(p, n)); p += n; continue; }
    s += "\\x";
    s += hex[b >> 4];
    s += hex[b & 15];
    ++p;
  }
  return s;
}

Status check_input_file(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status link = fs::symlink_status(path, ec);
  if (ec || !fs::exists(link)) return InputError{path, "", "no such " + what};
  const fs::file_status st = fs::status(path, ec);
  if (ec == std::errc::too_many_symbolic_link_levels)
    return InputError{path, "", "symbolic-link loop (too many levels of symbolic links), expected a " + what};
  if (ec || !fs::exists(st)) {
    std::error_code ec2;
    const fs::path target = fs::read_symlink(path, ec2);
    return InputError{path, "", "dangling symbolic link" + (ec2 ? std::string() : " to '" + printable(target.string()) + "'") +
                                    ", expected a " + what};
  }
  const char* kind = fs::is_directory(st)       ? "a directory"
                     : fs::is_fifo(st)           ? "a FIFO (named pipe)"
                     : fs::is_character_file(st) ? "a character device"
                     : fs::is_block_file(st)     ? "a block device"
                     : fs::is_socket(st)         ? "a socket"
                     : fs::is_regular_file(st)   ? nullptr
                                                 : "not a regular file";
  if (kind) return InputError{path, "", std::string(kind) + ", expected a " + what};
  return Ok{};
}

Result<std::string> read_input_file(const std::string& path, const std::string& what,
                                    unsigned long long max_bytes) {
  if (auto s = check_input_file(path, what); !s) return s.error();
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return InputError{path, "", "cannot read " + what + " (" + ec.message() + ")"};
  if (size > max_bytes)
    return InputError{path, "", what + " is " + std::to_string(size >> 20) + " MiB, larger than the " +
                                    std::to_string(max_bytes >> 20) + " MiB this reader accepts"};
  std::ifstream in(path, std::ios::binary);
  if (!in) return InputError{path, "", "cannot open " + what + " (" + std::string(std::strerror(errno)) + ")"};
  std::string text;
  text.reserve(static_cast<size_t>(size) + kInputPadding);
  text.resize(static_cast<size_t>(size));
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) return InputError{path, "", "cannot read " + what};
  return text;
}

std::string fixed_digits(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

}  // namespace plm
