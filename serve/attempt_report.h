#pragma once
// One trial attempt as the browser reports it (POST .../attempts), parsed and
// checked at the edge before anything reaches the scheduler. Times are the
// page's own clock in milliseconds (performance.now(), which event.timeStamp
// and requestAnimationFrame share), so only differences matter.
//   {"attempt_id": "c0ffee-1", "practice": false, "trial": 5, "attempt": 1, "slot": 7,
//    "onset_ms": 1234.5, "frames_ms": [1251.2, ...],
//    "clicks": [{"position": 2, "t_ms": 3100.0, "input": "mouse"}, ...],
//    "timeout": false}
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiment/trial_scheduler.h"
#include "stimuli/result.h"

namespace plm::serve {

struct ClickReport {
  int position = 0;  // schema::Position, 0..3
  double t_ms = 0;
  experiment::InputMethod input = experiment::InputMethod::mouse;
};

struct AttemptReport {
  std::string attempt_id;  // the client's id of this submission: 8-64 of [A-Za-z0-9_-]
  bool practice = false;
  int trial = 0, attempt = 0, slot = 0;  // the screen answered, as GET .../screen gave it
  double onset_ms = 0;                   // the trial's first presented frame
  std::vector<double> frames_ms;         // later presented frames (at most 4000), increasing
  std::vector<ClickReport> clicks;       // at most 32, in time order, none before onset
  bool timeout = false;                  // the page's time limit ran out without an answer
};

// Parses and validates a request body; errors name the key
// ("request:key clicks[1].position: expected an integer in [0, 3]"), and
// reject reports that cannot be a trial: clicks that never select two
// walkers without `timeout`, clicks after the second selection, both.
Result<AttemptReport> parse_attempt_report(const nlohmann::json& body);

}  // namespace plm::serve
