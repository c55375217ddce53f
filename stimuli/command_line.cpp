#include "stimuli/command_line.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace plm::cli {

std::optional<unsigned long long> parse_whole_number(const std::string& in, unsigned long long lo,
                                                     unsigned long long hi) {
  const bool digits = !in.empty() && std::all_of(in.begin(), in.end(), [](unsigned char c) { return std::isdigit(c); });
  if (!digits) return std::nullopt;
  errno = 0;
  const unsigned long long v = std::strtoull(in.c_str(), nullptr, 10);
  if (errno == ERANGE || v < lo || v > hi) return std::nullopt;
  return v;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) == b[j - 1];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (same ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string closest_name(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_d = 3;  // suggest only within two edits
  for (const auto& n : names)
    if (const std::size_t d = edit_distance(word, n); d < best_d) best = n, best_d = d;
  return best;
}

void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_TRIM_THRESHOLD, 128 << 20);
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
#endif
}

}  // namespace plm::cli
