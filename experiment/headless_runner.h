#pragma once
// Drives a TrialScheduler without a window: a virtual clock, frames presented
// at the refresh rate, and a responder (simulated observer or replay of a
// recorded session) answering each trial. Optionally follows the wall clock
// (time_scale > 0) so that a headless run takes real time, e.g. to be killed.
#include <atomic>
#include <vector>

#include "experiment/responder.h"
#include "experiment/trial_scheduler.h"

namespace plm::experiment {

struct HeadlessOptions {
  double refresh_hz = 60.0;
  double start_s = 0.0;          // virtual time of start()
  double time_scale = 0.0;       // 0: as fast as possible; s > 0: sleep so virtual time runs s x wall time
  double instructions_s = 2.0;   // how long the instruction screen is read
  const std::atomic<bool>* stop = nullptr;  // set (e.g. by a signal) -> abort("signal")
  double pause_s = 1.0;          // how long a responder's pause lasts
};

// Runs until the scheduler finishes. Returns the sink error if one occurred.
Status run_headless(TrialScheduler& scheduler, Responder& responder, const HeadlessOptions& options);

}  // namespace plm::experiment
