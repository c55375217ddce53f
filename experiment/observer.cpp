#include "experiment/observer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "stimuli/json_reader.h"

#if PLM_HAVE_METRIC
#include "metric/metric.h"
#endif

namespace plm::experiment {
namespace {

const char* kind_name(TruthKind k) {
  switch (k) {
    case TruthKind::style: return "style";
    case TruthKind::matrix: return "matrix";
    case TruthKind::metric: return "metric";
  }
  return "style";
}

const char* rule_name(ChoiceRule r) { return r == ChoiceRule::softmax ? "softmax" : "argmin"; }

std::string resolve(const ObserverConfig& c) {
  namespace fs = std::filesystem;
  fs::path p(c.truth_path);
  if (p.is_relative() && !c.source_path.empty()) p = fs::path(c.source_path).parent_path() / p;
  return p.string();
}

// Euclidean distances of standardised style vectors: each style entry is
// centred and scaled to unit SD over the set so no entry dominates by its unit.
Result<std::vector<double>> style_truth(const StimulusSetSummary& set, const std::string& file) {
  size_t n = set.walkers.size(), d = set.walkers.empty() ? 0 : set.walkers[0].style.size();
  for (const auto& w : set.walkers)
    if (w.style.empty() || w.style.size() != d)
      return InputError{file, "key truth.kind",
                        "truth kind style needs a style vector on every walker; walker " + w.id + " has " +
                            std::to_string(w.style.size()) + " entries"};
  std::vector<double> mean(d, 0.0), sd(d, 0.0);
  for (const auto& w : set.walkers)
    for (size_t k = 0; k < d; ++k) mean[k] += w.style[k] / double(n);
  for (const auto& w : set.walkers)
    for (size_t k = 0; k < d; ++k) sd[k] += (w.style[k] - mean[k]) * (w.style[k] - mean[k]) / double(n);
  std::vector<double> t(n * n, 0.0);
  for (size_t a = 0; a < n; ++a)
    for (size_t b = 0; b < n; ++b) {
      double s = 0;
      for (size_t k = 0; k < d; ++k) {
        if (sd[k] <= 1e-12) continue;  // a constant entry carries no difference
        double x = (set.walkers[a].style[k] - set.walkers[b].style[k]) / std::sqrt(sd[k]);
        s += x * x;
      }
      t[a * n + b] = std::sqrt(s);
    }
  return t;
}

Result<std::vector<double>> matrix_truth(const StimulusSetSummary& set, const std::string& path) {
  auto j = read_json_file(path, "difference matrix");
  if (!j) return j.error();
  // A plm-analyze matrix.json carries more than the truth needs.
  JsonObjectReader r(*j, path, "", UnknownKeys::allowed);
  r.required("walkers").required("difference");
  std::vector<std::string> ids;
  r.strings("walkers", ids);
  const nlohmann::json* dp = r.value("difference");
  if (auto e = r.finish()) return *e;
  const nlohmann::json& d = *dp;
  if (!d.is_array() || d.size() != ids.size())
    return InputError{path, "key difference", "expected a " + std::to_string(ids.size()) + " x " +
                                                  std::to_string(ids.size()) + " array"};
  size_t n = set.walkers.size();
  std::vector<int> map(n, -1);
  for (size_t a = 0; a < n; ++a) {
    for (size_t i = 0; i < ids.size(); ++i)
      if (ids[i] == set.walkers[a].id) map[a] = int(i);
    if (map[a] < 0) return InputError{path, "key walkers", "walker " + set.walkers[a].id + " of the set is missing"};
  }
  std::vector<double> t(n * n, 0.0);
  for (size_t a = 0; a < n; ++a)
    for (size_t b = 0; b < n; ++b) {
      if (a == b) continue;
      size_t i = size_t(map[a]), k = size_t(map[b]);
      std::string where = "key difference[" + std::to_string(i) + "][" + std::to_string(k) + "]";
      if (!d[i].is_array() || d[i].size() != ids.size()) return InputError{path, "key difference[" + std::to_string(i) + "]", "expected a row of " + std::to_string(ids.size()) + " numbers"};
      if (!d[i][k].is_number())
        return InputError{path, where, d[i][k].is_null() ? "pair never shown (null); the truth needs every pair"
                                                         : "expected a number"};
      double v = d[i][k].get<double>();
      if (!std::isfinite(v) || v < 0) return InputError{path, where, "expected a non-negative number"};
      t[a * n + b] = v;
    }
  return t;
}

// `set` is null when the caller opened the set's summary alone.
Result<std::vector<double>> metric_truth(const StimulusSet* set, const std::string& path) {
  if (!set) return InputError{path, "key truth.kind", "truth kind metric needs the set's frames (opened without them)"};
#if PLM_HAVE_METRIC
  auto m = plm::Metric::load(path);
  if (!m) return m.error();
  size_t n = set->walkers.size();
  // Features once per walker, then every pair (the clip distance is symmetric).
  std::vector<plm::WalkerFeatures> f;
  for (const auto& w : set->walkers) f.push_back(m->prepare(w));
  std::vector<double> t(n * n, 0.0);
  for (size_t a = 0; a < n; ++a)
    for (size_t b = a + 1; b < n; ++b) t[a * n + b] = t[b * n + a] = m->clip_distance(f[a], f[b]);
  return t;
#else
  (void)set;
  return InputError{path, "key truth.kind", "this build has no metric library (truth kind metric unavailable)"};
#endif
}

}  // namespace

Result<ObserverConfig> observer_config_from_json(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object()) return InputError{file, "", "expected a JSON object"};
  ObserverConfig c;
  c.source_path = file;
  JsonObjectReader f(j, file);
  bool has_truth = j.contains("truth");
  std::string kind = "style";
  f.object("truth", [&](JsonObjectReader& t) {
    t.string("kind", kind);
    t.string("path", c.truth_path);
  });
  std::string rule = "argmin";
  f.string("choice_rule", rule);
  f.number("noise_sd", c.noise_sd, 0, 100);
  // Relative to a typical distance (1): beyond 1000 every pair is equally likely.
  f.number("temperature", c.temperature, 0, 1000);
  f.number("lapse_rate", c.lapse_rate, 0, 1);
  f.number("rt_log_mean", c.rt_log_mean, -10, 10);
  f.number("rt_log_sd", c.rt_log_sd, 0, 10);
  f.number("timeout_rate", c.timeout_rate, 0, 1);
  f.number("first_click_fraction", c.first_click_fraction, 0, 1);
  f.integer64("seed", c.seed);
  if (const nlohmann::json* d = f.value("demographics"); d && !d->is_null()) {
    if (!d->is_object()) f.fail("demographics", "expected an object of answers (field: value), found " + json_type_name(*d));
    else c.demographics = *d;
  }
  if (auto e = f.finish()) return *e;
  if (!has_truth) return InputError{file, "key truth", "missing (expected {\"kind\": ..., \"path\": ...})"};
  if (kind == "style") c.truth_kind = TruthKind::style;
  else if (kind == "matrix") c.truth_kind = TruthKind::matrix;
  else if (kind == "metric") c.truth_kind = TruthKind::metric;
  else return InputError{file, "key truth.kind", "expected \"style\", \"matrix\" or \"metric\""};
  if (rule == "argmin") c.choice_rule = ChoiceRule::argmin;
  else if (rule == "softmax") c.choice_rule = ChoiceRule::softmax;
  else return InputError{file, "key choice_rule", "expected \"argmin\" or \"softmax\""};
  if (!(c.temperature > 0)) return InputError{file, "key temperature", "must be above 0"};
  if (c.truth_kind != TruthKind::style && c.truth_path.empty())
    return InputError{file, "key truth.path", "missing (truth kind " + kind + " needs a file)"};
  if (c.timeout_rate >= 1) return InputError{file, "key timeout_rate", "must be below 1 (the session would never end)"};
  return c;
}

Result<ObserverConfig> load_observer_config(const std::string& path) {
  auto j = read_json_file(path, "observer file");
  if (!j) return j.error();
  return observer_config_from_json(*j, path);
}

nlohmann::json to_json(const ObserverConfig& c) {
  nlohmann::json truth = {{"kind", kind_name(c.truth_kind)}};
  if (!c.truth_path.empty()) truth["path"] = c.truth_path;
  nlohmann::json j = {{"truth", truth},
                      {"choice_rule", rule_name(c.choice_rule)},
                      {"noise_sd", c.noise_sd},
                      {"temperature", c.temperature},
                      {"lapse_rate", c.lapse_rate},
                      {"rt_log_mean", c.rt_log_mean},
                      {"rt_log_sd", c.rt_log_sd},
                      {"timeout_rate", c.timeout_rate},
                      {"first_click_fraction", c.first_click_fraction}};
  j["seed"] = c.seed ? nlohmann::json(*c.seed) : nlohmann::json(nullptr);
  if (!c.demographics.is_null()) j["demographics"] = c.demographics;
  return j;
}

Result<SimulatedObserver> SimulatedObserver::create(const ObserverConfig& config, const StimulusSet& set,
                                                    long long fallback_seed) {
  return create(config, summarize(set), &set, fallback_seed);
}

Result<SimulatedObserver> SimulatedObserver::create(const ObserverConfig& config, const StimulusSetSummary& set,
                                                    const StimulusSet* frames, long long fallback_seed) {
  SimulatedObserver o;
  o.config_ = config;
  o.ids_ = set.ids();
  Result<std::vector<double>> t = std::vector<double>{};
  switch (config.truth_kind) {
    case TruthKind::style: t = style_truth(set, config.source_path); break;
    case TruthKind::matrix: t = matrix_truth(set, resolve(config)); break;
    case TruthKind::metric: t = metric_truth(frames, resolve(config)); break;
  }
  if (!t) return t.error();
  o.truth_ = std::move(*t);
  // Scale so the mean off-diagonal truth is 1: noise_sd is relative to a typical distance.
  size_t n = o.ids_.size();
  double sum = 0;
  for (size_t a = 0; a < n; ++a)
    for (size_t b = 0; b < n; ++b)
      if (a != b) sum += o.truth_[a * n + b];
  double mean = n > 1 ? sum / double(n * (n - 1)) : 0;
  o.scale_ = mean > 0 ? 1.0 / mean : 1.0;
  std::seed_seq s{std::uint32_t(std::uint64_t(config.seed.value_or(fallback_seed))),
                  std::uint32_t(std::uint64_t(config.seed.value_or(fallback_seed)) >> 32), 0x0b5e4u};
  o.rng_.seed(s);
  return o;
}

int SimulatedObserver::index(const std::string& id) const {
  for (size_t i = 0; i < ids_.size(); ++i)
    if (ids_[i] == id) return int(i);
  return -1;
}

double SimulatedObserver::truth(const std::string& a, const std::string& b) const {
  int i = index(a), k = index(b);
  if (i < 0 || k < 0) return 0;
  return truth_[size_t(i) * ids_.size() + size_t(k)];
}

namespace {

// The pair that looks closest when each distance is perceived with noise.
int argmin_pair(const double d[6], const double noise[6], double noise_sd) {
  int best = 0;
  double best_d = 1e300;
  for (int p = 0; p < 6; ++p) {
    double seen = d[p] + noise_sd * noise[p];
    if (seen < best_d) best_d = seen, best = p;
  }
  return best;
}

// A pair drawn with probability exp(-d/T) / sum exp(-d/T) by inverting the
// cumulative sum at u in [0, 1). Distances are taken from the smallest so a
// small T cannot underflow every weight.
int softmax_pair(const double d[6], double temperature, double u) {
  double lo = d[0];
  for (int p = 1; p < 6; ++p) lo = std::min(lo, d[p]);
  double w[6], sum = 0;
  for (int p = 0; p < 6; ++p) sum += w[p] = std::exp(-(d[p] - lo) / temperature);
  double at = u * sum;
  for (int p = 0; p < 5; ++p) {
    if (at < w[p]) return p;
    at -= w[p];
  }
  return 5;
}

}  // namespace

ObserverResponse SimulatedObserver::respond(const std::array<std::string, 4>& walkers, double time_limit_s) {
  static constexpr int kPairs[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  ObserverResponse r;
  // Draw every random number each trial, so one trial's outcome does not
  // shift the stream of the next.
  double u_timeout = rng_.unit(), u_lapse = rng_.unit();
  int lapse_pair = std::min(5, int(rng_.unit() * 6))  /* as recorded sessions were drawn */;
  double noise[6];
  for (double& x : noise) x = rng_.gaussian();
  double rt = std::exp(config_.rt_log_mean + config_.rt_log_sd * rng_.gaussian());
  bool order = rng_.unit() < 0.5;
  // Softmax draws one more, after the argmin stream (which stays as it was).
  const bool softmax = config_.choice_rule == ChoiceRule::softmax;
  double u_choice = softmax ? rng_.unit() : 0.0;
  if (u_timeout < config_.timeout_rate || rt >= time_limit_s) {
    r.timeout = true;
    return r;
  }
  double d[6];
  for (int p = 0; p < 6; ++p) d[p] = scale_ * truth(walkers[size_t(kPairs[p][0])], walkers[size_t(kPairs[p][1])]);
  int best = u_lapse < config_.lapse_rate ? lapse_pair
             : softmax                    ? softmax_pair(d, config_.temperature, u_choice)
                                          : argmin_pair(d, noise, config_.noise_sd);
  r.first = kPairs[best][order ? 0 : 1];
  r.second = kPairs[best][order ? 1 : 0];
  r.second_click_s = rt;
  r.first_click_s = rt * config_.first_click_fraction;
  return r;
}

}  // namespace plm::experiment
