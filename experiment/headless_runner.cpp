#include "experiment/headless_runner.h"

#include <chrono>
#include <thread>

namespace plm::experiment {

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
    if (sc.kind != ScreenKind::trial) {  // paused, instructions, practice explanation, break: passed at once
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
