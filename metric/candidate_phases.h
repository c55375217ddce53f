#pragma once
// The phases of each pair that can be its best alignment for some weights
// w ≥ 0, and the alignment over them. Phase φ of a pair can never win when an
// earlier phase is no worse in every group (argmin keeps the first of equals),
// nor, for w ≠ 0, when any phase is strictly better in every group (phase 0 is
// always kept, for w = 0). Walking loops leave a handful of the N phases, so an
// alignment reads a few rows per pair instead of N: exact, not a heuristic.
#include <cstdint>
#include <vector>

#include "metric/difference_bank.h"

namespace plm {

struct CandidatePhases {
  int groups = 0;
  std::vector<size_t> begin;  // #pairs + 1 offsets into phase and rows
  std::vector<int> phase;     // candidate phases of pair p: phase[begin[p] .. begin[p+1])
  std::vector<double> rows;   // their rows of P, `groups` values each
  size_t count(int pair) const { return begin[pair + 1] - begin[pair]; }
};

CandidatePhases candidate_phases(const PhaseGroupTable& P, int threads);

// phase[p] = argmin_φ P[p][φ]·w (the first of equals) for every p in rows.
// Returns a hash of the alignment (equal alignments, equal hashes).
uint64_t align(const CandidatePhases& C, const std::vector<int>& rows, const std::vector<double>& w,
               std::vector<int>& phase);

}  // namespace plm
