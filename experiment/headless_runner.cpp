#include "experiment/headless_runner.h"

#include <chrono>
#include <thread>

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

Status run_headless(TrialScheduler& s, Responder& responder, const HeadlessOptions& o) {
  const double period = 1.0 / o.refresh_hz;
  const auto wall0 = std::chrono::steady_clock::now();
  // Follow the wall clock when asked (time_scale virtual seconds per second).
  auto wait_until = [&](double t) {
    if (o.time_scale <= 0) return;
    auto target = wall0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>((t - o.start_s) / o.time_scale));
    std::this_thread::sleep_until(target);
  };
  auto stop_requested = [&] { return o.stop && o.stop->load(std::memory_order_relaxed); };

  double t = o.start_s;
  s.start(t);
  t += o.instructions_s;
  wait_until(t);
  if (stop_requested()) s.abort(t, "signal");
  s.proceed(t);
  while (!s.finished()) {
    if (stop_requested()) {
      s.abort(t, "signal");
      break;
    }
    ScreenState sc = s.screen();
    if (sc.kind == ScreenKind::fixation) {
      // Step through the fixation frame by frame so a signal is noticed promptly.
      double end = *s.next_deadline();
      while (t < end && !stop_requested()) {
        t = std::min(end, t + period);
        wait_until(t);
      }
      s.update(t);
      continue;
    }
    if (sc.kind != ScreenKind::trial) {  // paused or instructions: nothing drives them here
      s.resume(t);
      s.proceed(t);
      continue;
    }
    // First frame of the trial: its swap is the onset.
    wait_until(t);
    s.frame_presented(t, period);
    const double onset = *s.screen().onset_s;
    Response r = responder.respond(s.screen(), s.config().time_limit_s);
    const int trial = sc.trial, attempt = sc.attempt;
    const bool practice = sc.practice;
    bool first_done = false;
    auto same_trial = [&] {
      ScreenState now = s.screen();
      return now.kind == ScreenKind::trial && now.trial == trial && now.attempt == attempt &&
             now.practice == practice;
    };
    while (!s.finished()) {
      double next = t + period;
      // Input between frames is delivered at its own time, not the frame's.
      if (r.kind == Response::answer) {
        if (!first_done && onset + r.first_click_s <= next) {
          double tc = onset + r.first_click_s;
          wait_until(tc);
          s.update(tc);
          if (!same_trial()) break;
          s.select(r.first, tc, r.method);
          first_done = true;
        }
        if (first_done && onset + r.second_click_s <= next) {
          double tc = onset + r.second_click_s;
          wait_until(tc);
          s.update(tc);
          if (!same_trial()) break;
          s.select(r.second, tc, r.method);
          t = tc;
          break;
        }
      } else if ((r.kind == Response::pause || r.kind == Response::abort) && onset + r.first_click_s <= next) {
        double tc = onset + r.first_click_s;
        wait_until(tc);
        if (r.kind == Response::abort) {
          s.abort(tc, "replay: the recorded session ended here");
        } else {
          s.pause(tc);
          t = tc + o.pause_s;
          wait_until(t);
          s.resume(t);
        }
        break;
      }
      t = next;
      wait_until(t);
      if (stop_requested()) break;
      s.update(t);
      if (!same_trial()) break;
      s.frame_presented(t, period);
    }
  }
  if (s.sink_error()) return *s.sink_error();
  return Ok{};
}

}  // namespace plm::experiment
