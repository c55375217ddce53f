#pragma once
// Drives a TrialScheduler without a window: a virtual clock, frames presented
// at the refresh rate, and a responder (simulated observer or replay of a
// recorded session) answering each trial. Optionally follows the wall clock
// (time_scale > 0) so that a headless run takes real time, e.g. to be killed.
#include <atomic>
#include <map>
#include <tuple>
#include <vector>

#include "experiment/observer.h"
#include "experiment/trial_scheduler.h"

namespace plm::experiment {

// What the responder does on one trial attempt.
struct Response {
  enum Kind { answer, timeout, pause, abort } kind = timeout;
  int first = -1, second = -1;  // positions, answer only
  double first_click_s = 0, second_click_s = 0;  // from onset; pause/abort: when (first_click_s)
  InputMethod method = InputMethod::simulated;
};

class Responder {
 public:
  virtual ~Responder() = default;
  // Called once per trial attempt, at onset, with the trial screen.
  virtual Response respond(const ScreenState& trial, double time_limit_s) = 0;
};

// The simulated observer as a responder.
class ObserverResponder : public Responder {
 public:
  explicit ObserverResponder(SimulatedObserver& o) : observer_(o) {}
  Response respond(const ScreenState& trial, double time_limit_s) override;

 private:
  SimulatedObserver& observer_;
};

// Answers with a recorded session's choices and times: the recorded attempt
// with the same (practice, trial, attempt) is repeated; a recorded aborted
// attempt becomes a pause (and, when it is the last one, the run aborts).
class ReplayResponder : public Responder {
 public:
  explicit ReplayResponder(const std::vector<schema::AttemptRecord>& recorded);
  Response respond(const ScreenState& trial, double time_limit_s) override;

 private:
  std::map<std::tuple<bool, int, int>, schema::AttemptRecord> by_key_;
  std::tuple<bool, int, int> last_key_{};
};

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
