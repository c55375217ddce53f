#pragma once
// The trial logic as a pure state machine: no OpenGL, no SQLite, no clock of
// its own. The front end (a window, the headless runner, a test) feeds it the
// time of every input and presented frame; it reports each finished attempt
// and each event to an AttemptSink the moment it happens.
//
// Screens: [form] -> instructions -> [practice_intro] -> (fixation -> trial
// [-> break])* -> end, with a pause overlay.
// Rules:
//  - The participant form comes first when start() asks for it (a person in a
//    window whose session has no demographics yet); form_done() leaves it.
//  - The practice explanation (texts.practice) follows the instructions when
//    the session is in its practice trials; any key or click leaves it.
//  - With break_every_trials = N > 0, a break screen follows every N-th
//    answered real trial (not the last); any key or click ends it.
//  - Pausing on a message screen (form, instructions, practice explanation,
//    break) and resuming returns to it.
//  - A click (or key 1-4) highlights a walker; a second click on it deselects;
//    the second selected walker ends the trial as answered (chosen_1 = the
//    walker selected first, chosen_2 = second; first_click_s is the time the
//    walker that became chosen_1 was selected).
//  - Onset is the first frame_presented() after the trial screen is entered;
//    click times are measured from it, using the times given with the input.
//  - The time limit runs from onset; when it passes, the attempt is logged as
//    timeout and the next plan slot is shown (after the fixation screen) as a
//    new attempt of the same trial: timeouts do not count.
//  - Practice trials come first (practice = true, never counted), then the
//    real ones; each kind has its own trial numbers and slots.
//  - Pausing during a trial ends that attempt as 'aborted' (time paused must
//    not count toward the limit nor the response time); after resume the
//    fixation screen and the next slot follow, as a new attempt.
//  - abort() logs the current attempt (if any) as aborted and ends the session
//    as aborted. After `trials` answered real trials the session is completed.
//  - When the plan runs out of slots the session ends as aborted (event
//    plan_exhausted).
//  - When the sink fails (disk full, ...), the session stops at once as aborted
//    and sink_error() holds the error.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "experiment/study_config.h"
#include "schema/session_db.h"

namespace plm::experiment {

enum class InputMethod { mouse, keyboard, simulated };
const char* to_string(InputMethod m);

enum class ScreenKind { instructions, fixation, trial, paused, end, form, practice_intro, break_screen };
const char* to_string(ScreenKind k);  // "break" for break_screen
// Screens that wait for the participant to go on (form, instructions,
// practice explanation, break).
bool is_message_screen(ScreenKind k);

// Where finished attempts and events go (a SessionDb in experiment/session_log.h).
class AttemptSink {
 public:
  virtual ~AttemptSink() = default;
  virtual Status record(const schema::AttemptRecord& a) = 0;
  virtual Status event(const schema::EventRecord& e) = 0;
};

// What the front end draws now.
struct ScreenState {
  ScreenKind kind = ScreenKind::instructions;
  std::string text;          // the screen's text (formatted markup, screen_text.h); "" on a trial
  int trials_remaining = 0;  // of the current kind (practice or real)
  bool practice = false;
  std::array<std::string, 4> walkers;  // by schema::Position, trial only
  std::array<double, 4> phases{};      // start phase per walker, fraction of a cycle
  std::array<bool, 4> selected{};
  std::optional<double> onset_s;  // set after the trial's first presented frame
  // Extensions:
  int trial = 0, attempt = 0, slot = 0;  // of the trial shown (or next)
  double entered_s = 0;                  // session time the screen was entered
  ScreenKind paused_from = ScreenKind::instructions;  // underlying screen while paused
};

// Where a resumed session continues (see resume_point()).
struct ResumePoint {
  int practice_answered = 0, answered = 0;        // answered so far
  int next_practice_slot = 0, next_slot = 0;      // first unused slot of each kind
  int practice_attempt = 1, attempt = 1;          // attempt number of the next trial of each kind
};

// The resume point after the recorded attempts of a session.
ResumePoint resume_point(const std::vector<schema::AttemptRecord>& recorded);
// The session clock where a record stops (s): the latest onset + response or
// event time. A resumed session's clock continues from just after it.
double recorded_clock_end(const std::vector<schema::AttemptRecord>& attempts,
                          const std::vector<schema::EventRecord>& events);

class TrialScheduler {
 public:
  // `plan`: practice and real screens (schema::PlannedScreen::practice), each
  // kind in slot order. `sink` must outlive the scheduler.
  TrialScheduler(const StudyConfig& config, std::vector<schema::PlannedScreen> plan, AttemptSink& sink,
                 ResumePoint resume = {});

  // Shows the participant form when `participant_form`, else the instruction
  // screen (logs event "start" or "resume_session").
  void start(double t, bool participant_form = false);
  // The form was completed (its answers stored): logs event
  // "participant_form" and shows the instructions.
  void form_done(double t);
  // Leaves the instruction, practice-explanation or break screen (any key or click there).
  void proceed(double t);
  // A frame became visible at t (right after its buffer swap).
  void frame_presented(double t_after_swap, double refresh_period_s);
  // A click or key on walker `position` (0..3, schema::Position) at time t.
  void select(int position, double t, InputMethod method);
  // Time-driven transitions (fixation over, time limit); call at least once a frame.
  void update(double t);
  void pause(double t);
  void resume(double t);
  void abort(double t, std::string reason);
  void focus_changed(bool focused, double t);

  ScreenState screen() const { return screen_; }
  bool finished() const { return finished_; }
  schema::SessionStatus final_status() const { return status_; }
  const std::optional<InputError>& sink_error() const { return sink_error_; }

  // The next time update() would change something (fixation end, time limit),
  // or nullopt when only input can; for virtual clocks.
  std::optional<double> next_deadline() const;
  const StudyConfig& config() const { return config_; }
  int answered() const { return answered_; }
  int practice_answered() const { return practice_answered_; }

 private:
  void enter_fixation(double t);
  void enter_trial(double t);
  void end_attempt(schema::Outcome outcome, double t, InputMethod method);
  void after_attempt(double t);
  void enter_message(ScreenKind kind, const std::string& text, double t);
  void finish(schema::SessionStatus status, double t);
  void log_event(double t, const std::string& kind, const std::string& detail);
  bool in_practice() const { return practice_answered_ < config_.practice_trials; }
  const schema::PlannedScreen* next_screen() const;

  StudyConfig config_;
  std::vector<schema::PlannedScreen> practice_plan_, plan_;
  AttemptSink& sink_;
  ScreenState screen_;
  bool started_ = false, finished_ = false;
  schema::SessionStatus status_ = schema::SessionStatus::running;
  std::optional<InputError> sink_error_;
  int answered_ = 0, practice_answered_ = 0;
  int next_slot_ = 0, next_practice_slot_ = 0;
  int attempt_ = 1, practice_attempt_ = 1;
  bool break_due_ = false;  // the attempt that just ended completed a block of break_every_trials
  ScreenState paused_screen_;  // the message screen a pause interrupted
  // The trial being shown.
  const schema::PlannedScreen* current_ = nullptr;
  std::array<double, 4> selected_at_{};
  std::array<int, 2> order_{-1, -1};  // selected positions, in selection order
  double last_frame_s_ = -1;
  int frames_drawn_ = 0, frames_dropped_ = 0;
  double longest_frame_s_ = 0;
};

}  // namespace plm::experiment
