#include "serve/secret.h"

#include <sys/random.h>

#include <cerrno>
#include <fstream>
#include <stdexcept>

namespace plm::serve {

std::string random_token() {
  unsigned char bytes[32];
  size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = getrandom(bytes + got, sizeof bytes - got, 0);
    if (n < 0 && errno == EINTR) continue;
    // Without the kernel's generator no token is safe to hand out.
    if (n < 0) throw std::runtime_error("getrandom failed");
    got += size_t(n);
  }
  static const char* hex = "0123456789abcdef";
  std::string s;
  for (unsigned char b : bytes) {
    s += hex[b >> 4];
    s += hex[b & 15];
  }
  return s;
}

bool is_session_token(const std::string& s) {
  if (s.size() != 64) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

bool constant_time_equal(const std::string& a, const std::string& b) {
  // Every byte of the longer string is visited; only the lengths show in the time.
  const size_t n = std::max(a.size(), b.size());
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned char>(x ^ y);
  }
  return diff == 0;
}

Result<std::string> read_admin_token(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return InputError{path, "", "cannot open the admin token file"};
  std::string line;
  std::getline(in, line);
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
  if (line.empty()) return InputError{path, "line 1", "the admin token is empty"};
  if (line.size() < 16) return InputError{path, "line 1", "the admin token is shorter than 16 characters"};
  for (char c : line)
    if (static_cast<unsigned char>(c) <= ' ' || c == 127)
      return InputError{path, "line 1", "the admin token contains spaces or control characters"};
  return line;
}

}  // namespace plm::serve
