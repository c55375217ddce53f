#include "experiment/responder.h"

namespace plm::experiment {

Response ObserverResponder::respond(const ScreenState& trial, double time_limit_s) {
  ObserverResponse o = observer_.respond(trial.walkers, time_limit_s);
  Response r;
  if (o.timeout) return r;
  r.kind = Response::answer;
  r.first = o.first;
  r.second = o.second;
  r.first_click_s = o.first_click_s;
  r.second_click_s = o.second_click_s;
  r.method = InputMethod::simulated;
  return r;
}

ReplayResponder::ReplayResponder(const std::vector<schema::AttemptRecord>& recorded) {
  for (const auto& a : recorded) {
    auto key = std::make_tuple(a.practice, a.trial, a.attempt);
    by_key_[key] = a;
    // The last attempt in showing order: practice first, then by trial and attempt.
    auto order = [](const std::tuple<bool, int, int>& k) {
      return std::make_tuple(!std::get<0>(k), std::get<1>(k), std::get<2>(k));
    };
    if (by_key_.size() == 1 || order(key) > order(last_key_)) last_key_ = key;
  }
}

Response ReplayResponder::respond(const ScreenState& trial, double) {
  Response r;
  auto key = std::make_tuple(trial.practice, trial.trial, trial.attempt);
  auto it = by_key_.find(key);
  // Beyond the recording: the original session stopped here.
  if (it == by_key_.end()) {
    r.kind = Response::abort;
    return r;
  }
  const schema::AttemptRecord& a = it->second;
  if (a.outcome == schema::Outcome::timeout) return r;
  if (a.outcome == schema::Outcome::aborted) {
    r.kind = key == last_key_ ? Response::abort : Response::pause;
    r.first_click_s = 0.5;
    return r;
  }
  r.kind = Response::answer;
  for (int k = 0; k < 4; ++k) {
    if (trial.walkers[size_t(k)] == a.chosen_1) r.first = k;
    if (trial.walkers[size_t(k)] == a.chosen_2) r.second = k;
  }
  r.first_click_s = a.first_click_s.value_or(0);
  r.second_click_s = a.second_click_s.value_or(r.first_click_s);
  r.method = a.input_method == "mouse"      ? InputMethod::mouse
             : a.input_method == "keyboard" ? InputMethod::keyboard
                                            : InputMethod::simulated;
  if (r.first < 0 || r.second < 0) r.kind = Response::abort;  // recording does not fit the plan
  return r;
}

}  // namespace plm::experiment
