#pragma once
// Command-line conventions shared by the four tools: whole numbers (seeds,
// counts) are plain decimal digits, and a mistyped word is answered with the
// closest valid one. Kept free of any parser library; it lives in stimuli/
// because every tool links it.
#include <optional>
#include <string>
#include <vector>

namespace plm::cli {

// Plain decimal digits (leading zeros allowed, so "08" is 8) in [lo, hi];
// nullopt for anything else: "", "-1", "0x10", "1e3", "12x", out of range.
std::optional<unsigned long long> parse_whole_number(const std::string& text, unsigned long long lo,
                                                     unsigned long long hi);

// Levenshtein distance; `a` is compared case-insensitively against `b`.
std::size_t edit_distance(const std::string& a, const std::string& b);

// The name closest to `word` within two edits, or "" when none is.
std::string closest_name(const std::string& word, const std::vector<std::string>& names);

// Keeps memory the program frees for its own later use instead of handing it
// back to the kernel at once (glibc's trim and mmap thresholds raised to
// 128 MB and 32 MB). Why: each hand-back unmaps pages, and on a virtual
// machine that flushes the other CPUs' TLBs; it was about a third of a short
// headless session's time. Call first thing in main; a no-op off glibc.
void keep_freed_memory();

}  // namespace plm::cli
