#include "experiment/trial_scheduler.h"

#include <algorithm>

#include "experiment/screen_text.h"

namespace plm::experiment {

const char* to_string(InputMethod m) {
  switch (m) {
    case InputMethod::mouse: return "mouse";
    case InputMethod::keyboard: return "keyboard";
    case InputMethod::simulated: return "simulated";
  }
  return "";
}

const char* to_string(ScreenKind k) {
  switch (k) {
    case ScreenKind::instructions: return "instructions";
    case ScreenKind::fixation: return "fixation";
    case ScreenKind::trial: return "trial";
    case ScreenKind::paused: return "paused";
    case ScreenKind::end: return "end";
    case ScreenKind::form: return "form";
    case ScreenKind::practice_intro: return "practice_intro";
    case ScreenKind::break_screen: return "break";
  }
  return "";
}

bool is_message_screen(ScreenKind k) {
  return k == ScreenKind::form || k == ScreenKind::instructions || k == ScreenKind::practice_intro ||
         k == ScreenKind::break_screen;
}

double recorded_clock_end(const std::vector<schema::AttemptRecord>& attempts,
                          const std::vector<schema::EventRecord>& events) {
  double t = 0;
  for (const auto& x : attempts)
    if (x.onset_s) t = std::max(t, *x.onset_s + x.second_click_s.value_or(0));
  for (const auto& x : events) t = std::max(t, x.t_s);
  return t;
}

ResumePoint resume_point(const std::vector<schema::AttemptRecord>& recorded) {
  ResumePoint r;
  // Trial numbers are 1-based per kind; the next trial is one past the last
  // answered one, and its attempt number continues after any recorded
  // unanswered attempts of it.
  for (const auto& a : recorded) {
    int& answered = a.practice ? r.practice_answered : r.answered;
    int& next_slot = a.practice ? r.next_practice_slot : r.next_slot;
    next_slot = std::max(next_slot, a.slot + 1);
    if (a.outcome == schema::Outcome::answered) answered = std::max(answered, a.trial);
  }
  for (const auto& a : recorded) {
    int answered = a.practice ? r.practice_answered : r.answered;
    int& attempt = a.practice ? r.practice_attempt : r.attempt;
    if (a.trial == answered + 1) attempt = std::max(attempt, a.attempt + 1);
  }
  return r;
}

TrialScheduler::TrialScheduler(const StudyConfig& config, std::vector<schema::PlannedScreen> plan,
                               AttemptSink& sink, ResumePoint resume)
    : config_(config), sink_(sink) {
  for (auto& p : plan) (p.practice ? practice_plan_ : plan_).push_back(std::move(p));
  auto by_slot = [](const schema::PlannedScreen& a, const schema::PlannedScreen& b) { return a.slot < b.slot; };
  std::sort(practice_plan_.begin(), practice_plan_.end(), by_slot);
  std::sort(plan_.begin(), plan_.end(), by_slot);
  answered_ = resume.answered;
  practice_answered_ = std::min(resume.practice_answered, config_.practice_trials);
  next_slot_ = resume.next_slot;
  next_practice_slot_ = resume.next_practice_slot;
  attempt_ = resume.attempt;
  practice_attempt_ = resume.practice_attempt;
}

void TrialScheduler::log_event(double t, const std::string& kind, const std::string& detail) {
  if (sink_error_) return;
  Status s = sink_.event(schema::EventRecord{t, schema::utc_now_iso8601(), kind, detail});
  if (!s) {
    sink_error_ = s.error();
    finished_ = true;
    status_ = schema::SessionStatus::aborted;
    screen_ = ScreenState{};
    screen_.kind = ScreenKind::end;
    screen_.text = config_.texts.end;
  }
}

void TrialScheduler::start(double t, bool participant_form) {
  if (started_) return;
  started_ = true;
  bool resumed = answered_ > 0 || practice_answered_ > 0 || next_slot_ > 0 || next_practice_slot_ > 0;
  log_event(t, resumed ? "resume_session" : "start",
            resumed ? "answered " + std::to_string(answered_) + ", next slot " + std::to_string(next_slot_) : "");
  if (finished_) return;
  screen_ = ScreenState{};
  screen_.kind = participant_form ? ScreenKind::form : ScreenKind::instructions;
  screen_.text = participant_form ? config_.texts.form : config_.texts.instructions;
  screen_.trials_remaining = config_.trials - answered_;
  screen_.entered_s = t;
  if (answered_ >= config_.trials) finish(schema::SessionStatus::completed, t);
}

void TrialScheduler::form_done(double t) {
  if (finished_ || screen_.kind != ScreenKind::form) return;
  log_event(t, "participant_form", "completed");
  if (finished_) return;
  enter_message(ScreenKind::instructions, config_.texts.instructions, t);
}

void TrialScheduler::enter_message(ScreenKind kind, const std::string& text, double t) {
  ScreenState s;
  s.kind = kind;
  s.text = text;
  s.practice = in_practice();
  s.trials_remaining = s.practice ? config_.practice_trials - practice_answered_ : config_.trials - answered_;
  s.trial = (s.practice ? practice_answered_ : answered_) + 1;
  s.attempt = s.practice ? practice_attempt_ : attempt_;
  s.slot = s.practice ? next_practice_slot_ : next_slot_;
  s.entered_s = t;
  screen_ = s;
}

void TrialScheduler::proceed(double t) {
  if (finished_) return;
  if (screen_.kind == ScreenKind::instructions && in_practice() && !config_.texts.practice.empty()) {
    const std::string remaining = std::to_string(config_.practice_trials - practice_answered_);
    return enter_message(ScreenKind::practice_intro,
                         replace_placeholders(config_.texts.practice, {{"remaining", remaining}}), t);
  }
  if (screen_.kind == ScreenKind::instructions || screen_.kind == ScreenKind::practice_intro ||
      screen_.kind == ScreenKind::break_screen)
    enter_fixation(t);
}

const schema::PlannedScreen* TrialScheduler::next_screen() const {
  if (in_practice()) {
    return next_practice_slot_ < int(practice_plan_.size()) ? &practice_plan_[size_t(next_practice_slot_)] : nullptr;
  }
  return next_slot_ < int(plan_.size()) ? &plan_[size_t(next_slot_)] : nullptr;
}

void TrialScheduler::enter_fixation(double t) {
  bool practice = in_practice();
  ScreenState s;
  s.kind = ScreenKind::fixation;
  s.practice = practice;
  s.trials_remaining = practice ? config_.practice_trials - practice_answered_ : config_.trials - answered_;
  s.text = format_fixation(config_.texts.fixation, s.trials_remaining);
  s.trial = (practice ? practice_answered_ : answered_) + 1;
  s.attempt = practice ? practice_attempt_ : attempt_;
  s.slot = practice ? next_practice_slot_ : next_slot_;
  s.entered_s = t;
  screen_ = s;
  if (config_.fixation_s <= 0) enter_trial(t);
}

void TrialScheduler::enter_trial(double t) {
  const schema::PlannedScreen* p = next_screen();
  if (!p) {
    log_event(t, "plan_exhausted", "no plan slot left after " + std::to_string(next_slot_) + " slots");
    finish(schema::SessionStatus::aborted, t);
    return;
  }
  bool practice = in_practice();
  current_ = p;
  ScreenState s;
  s.kind = ScreenKind::trial;
  s.practice = practice;
  s.trials_remaining = practice ? config_.practice_trials - practice_answered_ : config_.trials - answered_;
  s.walkers = p->walkers;
  s.phases = p->phases;
  s.trial = (practice ? practice_answered_ : answered_) + 1;
  s.attempt = practice ? practice_attempt_ : attempt_;
  s.slot = p->slot;
  s.entered_s = t;
  screen_ = s;
  order_ = {-1, -1};
  selected_at_ = {};
  last_frame_s_ = -1;
  frames_drawn_ = frames_dropped_ = 0;
  longest_frame_s_ = 0;
  (practice ? next_practice_slot_ : next_slot_)++;
}

void TrialScheduler::frame_presented(double t, double refresh_period_s) {
  if (finished_ || screen_.kind != ScreenKind::trial) return;
  if (!screen_.onset_s) screen_.onset_s = t;
  ++frames_drawn_;
  if (last_frame_s_ >= 0) {
    double dt = t - last_frame_s_;
    longest_frame_s_ = std::max(longest_frame_s_, dt);
    // A frame is dropped when it came later than 1.5 refresh periods after the previous one.
    if (refresh_period_s > 0 && dt > 1.5 * refresh_period_s) ++frames_dropped_;
  }
  last_frame_s_ = t;
}

void TrialScheduler::select(int position, double t, InputMethod method) {
  if (finished_ || position < 0 || position > 3) return;
  if (is_message_screen(screen_.kind)) return proceed(t);
  if (screen_.kind != ScreenKind::trial) return;
  // Before the first frame is visible there is nothing to choose from.
  if (!screen_.onset_s) return;
  size_t k = size_t(position);
  if (screen_.selected[k]) {
    screen_.selected[k] = false;
    if (order_[0] == position) order_[0] = order_[1];
    order_[1] = -1;
    return;
  }
  screen_.selected[k] = true;
  selected_at_[k] = t;
  if (order_[0] < 0) {
    order_[0] = position;
    return;
  }
  order_[1] = position;
  end_attempt(schema::Outcome::answered, t, method);
  after_attempt(t);
}

void TrialScheduler::end_attempt(schema::Outcome outcome, double t, InputMethod method) {
  if (!current_) return;
  schema::AttemptRecord a;
  a.practice = screen_.practice;
  a.trial = screen_.trial;
  a.attempt = screen_.attempt;
  a.slot = current_->slot;
  a.walkers = current_->walkers;
  a.phases = current_->phases;
  a.outcome = outcome;
  a.onset_s = screen_.onset_s;
  if (outcome == schema::Outcome::answered) {
    double onset = *screen_.onset_s;
    a.chosen_1 = current_->walkers[size_t(order_[0])];
    a.chosen_2 = current_->walkers[size_t(order_[1])];
    a.first_click_s = selected_at_[size_t(order_[0])] - onset;
    a.second_click_s = t - onset;
    a.input_method = to_string(method);
  }
  a.frames_drawn = frames_drawn_;
  a.frames_dropped = frames_dropped_;
  if (frames_drawn_ > 1) a.longest_frame_s = longest_frame_s_;
  a.ended_at = schema::utc_now_iso8601();
  current_ = nullptr;
  bool practice = screen_.practice;
  break_due_ = false;
  if (outcome == schema::Outcome::answered) {
    (practice ? practice_answered_ : answered_)++;
    (practice ? practice_attempt_ : attempt_) = 1;
    break_due_ = !practice && config_.break_every_trials > 0 && answered_ % config_.break_every_trials == 0;
  } else {
    (practice ? practice_attempt_ : attempt_)++;
  }
  Status s = sink_.record(a);
  if (!s) {
    sink_error_ = s.error();
    finish(schema::SessionStatus::aborted, t);
  }
}

void TrialScheduler::after_attempt(double t) {
  if (finished_) return;
  if (answered_ >= config_.trials) return finish(schema::SessionStatus::completed, t);
  if (break_due_) {
    break_due_ = false;
    const std::map<std::string, std::string> values{{"done", std::to_string(answered_)},
                                                    {"total", std::to_string(config_.trials)},
                                                    {"remaining", std::to_string(config_.trials - answered_)}};
    return enter_message(ScreenKind::break_screen, replace_placeholders(config_.texts.break_text, values), t);
  }
  enter_fixation(t);
}

void TrialScheduler::update(double t) {
  if (finished_) return;
  if (screen_.kind == ScreenKind::fixation && t >= screen_.entered_s + config_.fixation_s) {
    enter_trial(t);
  }
  if (screen_.kind == ScreenKind::trial) {
    double from = screen_.onset_s.value_or(screen_.entered_s);
    if (t >= from + config_.time_limit_s) {
      end_attempt(schema::Outcome::timeout, t, InputMethod::simulated);
      after_attempt(t);
    }
  }
}

std::optional<double> TrialScheduler::next_deadline() const {
  if (finished_) return std::nullopt;
  if (screen_.kind == ScreenKind::fixation) return screen_.entered_s + config_.fixation_s;
  if (screen_.kind == ScreenKind::trial)
    return screen_.onset_s.value_or(screen_.entered_s) + config_.time_limit_s;
  return std::nullopt;
}

void TrialScheduler::pause(double t) {
  if (finished_ || screen_.kind == ScreenKind::paused || !started_) return;
  ScreenKind from = screen_.kind;
  log_event(t, "pause", to_string(from));
  if (from == ScreenKind::trial) end_attempt(schema::Outcome::aborted, t, InputMethod::simulated);
  if (finished_) return;
  paused_screen_ = screen_;
  ScreenState s = screen_;
  s.kind = ScreenKind::paused;
  s.paused_from = from;
  s.text = config_.texts.pause;
  s.selected = {};
  s.entered_s = t;
  screen_ = s;
}

void TrialScheduler::resume(double t) {
  if (finished_ || screen_.kind != ScreenKind::paused) return;
  log_event(t, "resume", "");
  if (finished_) return;
  if (is_message_screen(screen_.paused_from)) {
    // Back to the screen the pause interrupted.
    screen_ = paused_screen_;
    screen_.entered_s = t;
    return;
  }
  // After a pause the participant gets the fixation screen and a fresh slot.
  enter_fixation(t);
}

void TrialScheduler::abort(double t, std::string reason) {
  if (finished_) return;
  if (screen_.kind == ScreenKind::trial) end_attempt(schema::Outcome::aborted, t, InputMethod::simulated);
  log_event(t, "abort", reason);
  finish(schema::SessionStatus::aborted, t);
}

void TrialScheduler::focus_changed(bool focused, double t) {
  if (finished_) return;
  log_event(t, focused ? "focus_gained" : "focus_lost", to_string(screen_.kind));
}

void TrialScheduler::finish(schema::SessionStatus status, double t) {
  if (finished_ && status_ != schema::SessionStatus::running) return;
  finished_ = true;
  status_ = status;
  current_ = nullptr;
  ScreenState s;
  s.kind = ScreenKind::end;
  s.text = config_.texts.end;
  s.entered_s = t;
  screen_ = s;
  if (!sink_error_) {
    Status e = sink_.event(schema::EventRecord{t, schema::utc_now_iso8601(), "end", schema::to_string(status)});
    if (!e) sink_error_ = e.error();
  }
}

}  // namespace plm::experiment
