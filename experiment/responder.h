#pragma once
// Who answers a trial when no person does: a simulated observer, or the
// recorded answers of an earlier session (replay). The headless runner and
// the window front end both ask a Responder once per trial attempt, at onset.
#include <map>
#include <tuple>
#include <vector>

#include "experiment/observer.h"
#include "experiment/trial_scheduler.h"
#include "schema/session_db.h"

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

}  // namespace plm::experiment
