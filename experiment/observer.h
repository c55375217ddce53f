#pragma once
// A simulated participant (model observer) for CI and pilots. OBSERVER.json:
//   {"truth": {"kind": "style" | "matrix" | "metric", "path": "..."},
//    "choice_rule": "argmin" | "softmax", "noise_sd": 0.05, "temperature": 0.1,
//    "lapse_rate": 0.02, "rt_log_mean": 0.69, "rt_log_sd": 0.35,
//    "timeout_rate": 0.02, "first_click_fraction": 0.6, "seed": 7}
// truth.kind: style  = Euclidean distance of the walkers' standardised style
//                      vectors (each style entry centred and scaled to unit SD
//                      over the set); no path.
//             matrix = a matrix.json ("walkers" + "difference"); path needed.
//             metric = a fitted metric file (metric/metric.h); path needed.
// A relative path is relative to the observer file's folder.
// Per trial the 6 pair distances d_j are the truth scaled so the truth
// distances of the set have unit mean (noise_sd and temperature are then
// relative to a typical distance). choice_rule (default "argmin"):
//   argmin  = each d_j is perceived as d_j + N(0, noise_sd); the closest pair
//             is chosen (temperature unused).
//   softmax = pair j is chosen with probability exp(-d_j/T) / sum_k exp(-d_k/T),
//             T = temperature > 0 (default 0.1); no added noise (noise_sd unused).
// Either way, with probability lapse_rate a uniformly random pair instead.
// The response time (second click, from onset) is exp(N(rt_log_mean,
// rt_log_sd)) seconds; the first click comes at first_click_fraction of it.
// With probability timeout_rate, or when the response time exceeds the
// limit, the observer does not answer.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stimuli/random.h"
#include "stimuli/result.h"
#include "stimuli/stimulus_set.h"

namespace plm::experiment {

enum class TruthKind { style, matrix, metric };
enum class ChoiceRule { argmin, softmax };

struct ObserverConfig {
  TruthKind truth_kind = TruthKind::style;
  std::string truth_path;  // as written in the file ("" for style)
  ChoiceRule choice_rule = ChoiceRule::argmin;
  double noise_sd = 0.05;     // argmin only
  double temperature = 0.1;   // softmax only; > 0
  double lapse_rate = 0.02;
  double rt_log_mean = 0.6931471805599453;  // ln(2 s)
  double rt_log_sd = 0.35;
  double timeout_rate = 0.02;
  double first_click_fraction = 0.6;
  std::optional<long long> seed;
  // The simulated participant's answers to the study's demographic fields
  // (key "demographics", a JSON object; experiment/demographics.h checks it
  // against the study configuration); null when the file has none.
  nlohmann::json demographics;
  std::string source_path;  // the observer file, for relative truth paths and errors
};

Result<ObserverConfig> load_observer_config(const std::string& path);
Result<ObserverConfig> observer_config_from_json(const nlohmann::json& j, const std::string& file);
nlohmann::json to_json(const ObserverConfig& c);

// One trial's response; positions are schema::Position (0..3).
struct ObserverResponse {
  bool timeout = false;
  int first = -1, second = -1;       // positions clicked, in order
  double first_click_s = 0;          // from onset
  double second_click_s = 0;         // from onset
};

class SimulatedObserver {
 public:
  // Loads the ground truth for `set` once (a #walkers x #walkers matrix).
  // The generator is seeded with config.seed, or `fallback_seed` without one.
  static Result<SimulatedObserver> create(const ObserverConfig& config, const StimulusSet& set,
                                          long long fallback_seed);
  // The same from the set's summary: style and matrix truths read nothing
  // more; a metric truth needs `frames` (the set itself), else an error.
  static Result<SimulatedObserver> create(const ObserverConfig& config, const StimulusSetSummary& set,
                                          const StimulusSet* frames, long long fallback_seed);

  // Decides a trial showing `walkers` (ids by position) with the given limit.
  ObserverResponse respond(const std::array<std::string, 4>& walkers, double time_limit_s);

  // Ground-truth distance between two walkers of the set (as loaded, unscaled).
  double truth(const std::string& a, const std::string& b) const;
  const ObserverConfig& config() const { return config_; }
  const std::vector<std::string>& ids() const { return ids_; }

 private:
  SimulatedObserver() = default;
  int index(const std::string& id) const;
  ObserverConfig config_;
  std::vector<std::string> ids_;
  std::vector<double> truth_;  // row-major #ids x #ids
  double scale_ = 1.0;         // 1 / mean off-diagonal truth
  Random rng_;  // portable draws: same seed, same session everywhere
};

}  // namespace plm::experiment
