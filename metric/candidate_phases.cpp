#include "metric/candidate_phases.h"

#include <limits>

#include "stimuli/parallel.h"

namespace plm {

namespace {

// True when phase phi of the pair is beaten or tied (see the header) by another.
bool never_best(const double* r, int phi, const PhaseGroupTable& P, int pair) {
  const int G = P.groups;
  for (int f = 0; f < P.phases; ++f) {
    if (f == phi) continue;
    const double* o = P.row(pair, f);
    if (f < phi) {
      int g = 0;
      while (g < G && o[g] <= r[g]) ++g;
      if (g == G) return true;
    } else if (phi > 0) {
      int g = 0;
      while (g < G && o[g] < r[g]) ++g;
      if (g == G) return true;
    }
  }
  return false;
}

}  // namespace

CandidatePhases candidate_phases(const PhaseGroupTable& P, int threads) {
  CandidatePhases C;
  C.groups = P.groups;
  std::vector<std::vector<int>> kept(P.pairs);
  parallel_for(P.pairs, threads, [&](int p, int) {
    for (int f = 0; f < P.phases; ++f)
      if (!never_best(P.row(p, f), f, P, p)) kept[p].push_back(f);
  });
  C.begin.push_back(0);
  for (int p = 0; p < P.pairs; ++p) {
    for (int f : kept[p]) {
      C.phase.push_back(f);
      C.rows.insert(C.rows.end(), P.row(p, f), P.row(p, f) + P.groups);
    }
    C.begin.push_back(C.phase.size());
  }
  return C;
}

uint64_t align(const CandidatePhases& C, const std::vector<int>& rows, const std::vector<double>& w,
               std::vector<int>& phase) {
  const int G = C.groups;
  uint64_t h = 1469598103934665603ull;
  // Weights are often sparse (NNLS solutions, random starts): a zero weight
  // adds exactly nothing, so only the others are summed (in group order, as
  // predict() sums, for the same values).
  std::vector<int> used;
  for (int g = 0; g < G; ++g)
    if (w[g] != 0.0) used.push_back(g);
  for (int p : rows) {
    double best = std::numeric_limits<double>::infinity();
    int at = 0;
    for (size_t q = C.begin[p]; q < C.begin[p + 1]; ++q) {
      const double* r = C.rows.data() + q * G;
      double s = 0.0;
      for (int g : used) s += r[g] * w[g];
      if (s < best) best = s, at = C.phase[q];
    }
    phase[p] = at;
    h = (h ^ static_cast<uint64_t>(at + 1)) * 1099511628211ull;
  }
  return h;
}

}  // namespace plm
