#include "analysis/reliability.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "analysis/correlation.h"
#include "stimuli/random.h"

namespace plm::analysis {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

PairCounts zero_counts(int n) { return {Eigen::MatrixXi::Zero(n, n), Eigen::MatrixXi::Zero(n, n)}; }

void accumulate(PairCounts& into, const PairCounts& c) {
  into.shown += c.shown;
  into.chosen += c.chosen;
}

// Participants with at least one trial; the others carry no information.
std::vector<int> active(const std::vector<PairCounts>& pp) {
  std::vector<int> a;
  for (int p = 0; p < static_cast<int>(pp.size()); ++p)
    if (pp[p].shown.sum() > 0) a.push_back(p);
  return a;
}

}  // namespace

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (pos - i) * (v[i + 1] - v[i]);
}

std::vector<PairCounts> counts_per_participant(int n, int participants, const std::vector<Choice>& trials) {
  std::vector<PairCounts> pp(participants, zero_counts(n));
  for (const Choice& t : trials) add_trial(pp[t.participant], t);
  return pp;
}

SplitHalf split_half_reliability(const std::vector<PairCounts>& pp, int repeats, std::uint64_t seed) {
  SplitHalf s;
  std::vector<int> ids = active(pp);
  if (ids.size() < 2 || pp.empty()) return s;
  const int n = static_cast<int>(pp[0].shown.rows());
  Random rng(seed);
  std::vector<double> rs;
  const size_t half = ids.size() / 2;
  for (int rep = 0; rep < repeats; ++rep) {
    // A fresh random split of the participants into two halves.
    rng.shuffle(ids);
    PairCounts a = zero_counts(n), b = zero_counts(n);
    for (size_t i = 0; i < ids.size(); ++i) accumulate(i < half ? a : b, pp[ids[i]]);
    const double r = pearson_upper(difference_from_counts(a), difference_from_counts(b));
    if (r == r) rs.push_back(r);
  }
  if (rs.empty()) return s;
  s.available = true;
  s.repeats = static_cast<int>(rs.size());
  s.r = std::accumulate(rs.begin(), rs.end(), 0.0) / rs.size();
  s.r_p025 = percentile(rs, 0.025);
  s.r_p975 = percentile(rs, 0.975);
  s.spearman_brown = spearman_brown(s.r);
  return s;
}

BootstrapCi bootstrap_ci(const std::vector<PairCounts>& pp, int repeats, std::uint64_t seed) {
  BootstrapCi ci;
  std::vector<int> ids = active(pp);
  if (ids.empty()) return ci;
  const int n = static_cast<int>(pp[0].shown.rows());
  Random rng(seed);
  // Per cell (a < b) the resampled D values, one per repeat where the pair was shown.
  std::vector<std::vector<double>> cells(static_cast<size_t>(n) * n);
  for (int rep = 0; rep < repeats; ++rep) {
    PairCounts sum = zero_counts(n);
    for (size_t i = 0; i < ids.size(); ++i) accumulate(sum, pp[ids[size_t(rng.below64(ids.size()))]]);
    const Eigen::MatrixXd d = difference_from_counts(sum);
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        if (present(d(a, b))) cells[a * n + b].push_back(d(a, b));
  }
  ci.repeats = repeats;
  ci.lo = Eigen::MatrixXd::Zero(n, n);
  ci.hi = Eigen::MatrixXd::Zero(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      auto& v = cells[a * n + b];
      ci.lo(a, b) = ci.lo(b, a) = percentile(v, 0.025);
      ci.hi(a, b) = ci.hi(b, a) = percentile(v, 0.975);
    }
  return ci;
}

std::vector<ParticipantAgreement> participant_agreement(int n, int participants, const std::vector<Choice>& trials) {
  std::vector<PairCounts> pp = counts_per_participant(n, participants, trials);
  PairCounts total = zero_counts(n);
  for (const auto& c : pp) accumulate(total, c);
  std::vector<ParticipantAgreement> out(participants);
  std::vector<Eigen::MatrixXd> loo(participants);
  for (int p = 0; p < participants; ++p) {
    // The rest's matrix: everything minus this participant's own counts.
    PairCounts rest{total.shown - pp[p].shown, total.chosen - pp[p].chosen};
    loo[p] = difference_from_counts(rest);
    out[p].correlation = pearson_upper(difference_from_counts(pp[p]), loo[p]);
  }
  std::vector<double> credit(participants, 0.0);
  for (const Choice& t : trials) {
    const Eigen::MatrixXd& d = loo[t.participant];
    if (!present(d(t.chosen_a, t.chosen_b))) continue;
    // The rest's most similar pair among the six on screen; ties share the credit.
    double best = std::numeric_limits<double>::infinity();
    int tied = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        const double v = d(t.shown[i], t.shown[j]);
        if (!present(v)) continue;
        if (v < best - 1e-12) best = v, tied = 1;
        else if (std::abs(v - best) <= 1e-12) ++tied;
      }
    ++out[t.participant].trials_scored;
    if (std::abs(d(t.chosen_a, t.chosen_b) - best) <= 1e-12) credit[t.participant] += 1.0 / tied;
  }
  for (int p = 0; p < participants; ++p)
    out[p].top_pair = out[p].trials_scored ? credit[p] / out[p].trials_scored : kNaN;
  return out;
}

}  // namespace plm::analysis
