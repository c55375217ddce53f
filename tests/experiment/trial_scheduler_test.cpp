// The trial state machine driven by hand, logging into memory.
#include "experiment/trial_scheduler.h"

#include <gtest/gtest.h>

#include "experiment/session_log.h"
#include "experiment/trial_plan.h"

using namespace plm::experiment;
using plm::schema::Outcome;

namespace {

std::vector<std::string> ids() { return {"A", "B", "C", "D", "E", "F", "G"}; }

StudyConfig small(int trials, int practice = 0) {
  StudyConfig c;
  c.trials = trials;
  c.practice_trials = practice;
  c.time_limit_s = 10;
  c.fixation_s = 1;
  return c;
}

struct Fixture {
  StudyConfig config;
  MemoryLog log;
  std::vector<plm::schema::PlannedScreen> plan;
  std::unique_ptr<TrialScheduler> s;
  explicit Fixture(StudyConfig c, ResumePoint r = {}) : config(c) {
    plan = *make_study_plan(config, ids(), 11);
    s = std::make_unique<TrialScheduler>(config, plan, log, r);
  }
  // Goes to the next trial screen and presents its first frame at t.
  void show_trial(double& t) {
    if (s->screen().kind == ScreenKind::instructions) s->proceed(t);
    ASSERT_EQ(s->screen().kind, ScreenKind::fixation);
    t = std::max(t, s->screen().entered_s) + config.fixation_s;
    s->update(t);
    ASSERT_EQ(s->screen().kind, ScreenKind::trial);
    s->frame_presented(t, 1.0 / 60);
  }
};

}  // namespace

TEST(TrialScheduler, ClickHighlightsSecondClickDeselectsSecondWalkerEndsTrial) {
  Fixture f(small(3));
  double t = 0;
  f.s->start(t);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::instructions);
  f.show_trial(t);
  double onset = t;
  ScreenState sc = f.s->screen();
  EXPECT_EQ(*sc.onset_s, onset);
  EXPECT_EQ(sc.walkers, f.plan[0].walkers);

  f.s->select(1, onset + 0.5, InputMethod::mouse);
  EXPECT_TRUE(f.s->screen().selected[1]);
  f.s->select(1, onset + 0.7, InputMethod::mouse);  // deselect
  EXPECT_FALSE(f.s->screen().selected[1]);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::trial);
  f.s->select(3, onset + 1.0, InputMethod::mouse);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::trial);
  EXPECT_TRUE(f.log.attempts.empty());
  f.s->select(0, onset + 1.75, InputMethod::keyboard);
  ASSERT_EQ(f.log.attempts.size(), 1u);
  const auto& a = f.log.attempts[0];
  EXPECT_EQ(a.outcome, Outcome::answered);
  EXPECT_EQ(a.chosen_1, f.plan[0].walkers[3]);
  EXPECT_EQ(a.chosen_2, f.plan[0].walkers[0]);
  EXPECT_DOUBLE_EQ(*a.first_click_s, 1.0);
  EXPECT_DOUBLE_EQ(*a.second_click_s, 1.75);
  EXPECT_EQ(a.input_method, "keyboard");
  EXPECT_EQ(a.trial, 1);
  EXPECT_EQ(a.attempt, 1);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::fixation);
  EXPECT_EQ(f.s->screen().trials_remaining, 2);
  EXPECT_EQ(f.s->screen().text, "2 trials remaining");
}

TEST(TrialScheduler, ResponseTimesUseInputTimesNotFrames) {
  Fixture f(small(1));
  double t = 0;
  f.s->start(t);
  f.show_trial(t);
  double onset = t;
  f.s->frame_presented(onset + 1.0 / 60, 1.0 / 60);
  f.s->select(2, onset + 0.0123, InputMethod::mouse);
  f.s->select(1, onset + 0.4567, InputMethod::mouse);
  ASSERT_EQ(f.log.attempts.size(), 1u);
  EXPECT_NEAR(*f.log.attempts[0].first_click_s, 0.0123, 1e-12);
  EXPECT_NEAR(*f.log.attempts[0].second_click_s, 0.4567, 1e-12);
  EXPECT_TRUE(f.s->finished());
  EXPECT_EQ(f.s->final_status(), plm::schema::SessionStatus::completed);
}

TEST(TrialScheduler, TimeoutGivesAnotherAttemptWithAFreshSlotAndDoesNotCount) {
  Fixture f(small(2));
  double t = 0;
  f.s->start(t);
  f.show_trial(t);
  f.s->select(0, t + 1, InputMethod::mouse);
  f.s->update(t + 9.99);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::trial);
  t += 10;
  f.s->update(t);
  ASSERT_EQ(f.log.attempts.size(), 1u);
  EXPECT_EQ(f.log.attempts[0].outcome, Outcome::timeout);
  EXPECT_EQ(f.log.attempts[0].chosen_1, "");
  EXPECT_EQ(f.log.attempts[0].slot, 0);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::fixation);
  EXPECT_EQ(f.s->screen().trials_remaining, 2);  // not counted
  f.show_trial(t);
  ScreenState sc = f.s->screen();
  EXPECT_EQ(sc.trial, 1);
  EXPECT_EQ(sc.attempt, 2);
  EXPECT_EQ(sc.slot, 1);
  EXPECT_EQ(sc.walkers, f.plan[1].walkers);  // the next planned screen
  EXPECT_FALSE(sc.selected[0]);
  f.s->select(0, t + 1, InputMethod::mouse);
  f.s->select(1, t + 2, InputMethod::mouse);
  ASSERT_EQ(f.log.attempts.size(), 2u);
  EXPECT_EQ(f.log.attempts[1].trial, 1);
  EXPECT_EQ(f.log.attempts[1].attempt, 2);
  EXPECT_EQ(f.log.attempts[1].slot, 1);
  f.show_trial(t);
  EXPECT_EQ(f.s->screen().trial, 2);
  EXPECT_EQ(f.s->screen().attempt, 1);
  EXPECT_EQ(f.s->screen().slot, 2);
}

TEST(TrialScheduler, FixationLastsItsTimeAndShowsRemaining) {
  StudyConfig c = small(5);
  c.fixation_s = 0.75;
  c.texts.fixation = "noch {remaining}";
  Fixture f(c);
  f.s->start(0);
  f.s->proceed(0);
  EXPECT_EQ(f.s->screen().text, "noch 5");
  f.s->update(0.74);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::fixation);
  f.s->update(0.75);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::trial);
}

TEST(TrialScheduler, PracticeTrialsComeFirstFlaggedAndUncounted) {
  Fixture f(small(2, 2));
  double t = 0;
  f.s->start(t);
  for (int k = 0; k < 4; ++k) {
    f.show_trial(t);
    EXPECT_EQ(f.s->screen().practice, k < 2);
    f.s->select(0, t + 0.5, InputMethod::mouse);
    f.s->select(1, t + 1, InputMethod::mouse);
  }
  ASSERT_EQ(f.log.attempts.size(), 4u);
  EXPECT_TRUE(f.log.attempts[0].practice);
  EXPECT_TRUE(f.log.attempts[1].practice);
  EXPECT_FALSE(f.log.attempts[2].practice);
  EXPECT_EQ(f.log.attempts[2].trial, 1);
  EXPECT_EQ(f.log.attempts[3].trial, 2);
  EXPECT_TRUE(f.s->finished());
  EXPECT_EQ(f.s->answered(), 2);
}

TEST(TrialScheduler, AbortLogsTheCurrentAttemptAndEndsAborted) {
  Fixture f(small(3));
  double t = 0;
  f.s->start(t);
  f.show_trial(t);
  f.s->select(2, t + 0.2, InputMethod::mouse);
  f.s->abort(t + 0.5, "quit");
  ASSERT_EQ(f.log.attempts.size(), 1u);
  EXPECT_EQ(f.log.attempts[0].outcome, Outcome::aborted);
  EXPECT_TRUE(f.s->finished());
  EXPECT_EQ(f.s->final_status(), plm::schema::SessionStatus::aborted);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::end);
  bool logged = false;
  for (const auto& e : f.log.events) logged = logged || (e.kind == "abort" && e.detail == "quit");
  EXPECT_TRUE(logged);
}

TEST(TrialScheduler, PauseAbortsTheAttemptAndResumeShowsAFreshSlot) {
  Fixture f(small(3));
  double t = 0;
  f.s->start(t);
  f.show_trial(t);
  f.s->pause(t + 3);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::paused);
  ASSERT_EQ(f.log.attempts.size(), 1u);
  EXPECT_EQ(f.log.attempts[0].outcome, Outcome::aborted);
  f.s->update(t + 100);  // paused time does not time out anything
  EXPECT_EQ(f.log.attempts.size(), 1u);
  t += 100;
  f.s->resume(t);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::fixation);
  f.show_trial(t);
  EXPECT_EQ(f.s->screen().slot, 1);
  EXPECT_EQ(f.s->screen().attempt, 2);
}

TEST(TrialScheduler, DroppedFramesAreCounted) {
  Fixture f(small(1));
  double t = 0;
  f.s->start(t);
  f.show_trial(t);
  double p = 1.0 / 60;
  f.s->frame_presented(t + p, p);
  f.s->frame_presented(t + 2 * p, p);
  f.s->frame_presented(t + 4 * p, p);  // one frame missed
  f.s->frame_presented(t + 5 * p, p);
  f.s->select(0, t + 6 * p, InputMethod::mouse);
  f.s->select(1, t + 6 * p, InputMethod::mouse);
  ASSERT_EQ(f.log.attempts.size(), 1u);
  EXPECT_EQ(f.log.attempts[0].frames_drawn, 5);
  EXPECT_EQ(f.log.attempts[0].frames_dropped, 1);
  EXPECT_NEAR(*f.log.attempts[0].longest_frame_s, 2 * p, 1e-12);
}

TEST(TrialScheduler, ResumeContinuesWhereTheRecordStops) {
  Fixture first(small(4));
  double t = 0;
  first.s->start(t);
  first.show_trial(t);
  first.s->select(0, t + 1, InputMethod::mouse);
  first.s->select(1, t + 2, InputMethod::mouse);
  first.show_trial(t);
  t += 10;
  first.s->update(t);  // trial 2 attempt 1 timed out
  ResumePoint r = resume_point(first.log.attempts);
  EXPECT_EQ(r.answered, 1);
  EXPECT_EQ(r.next_slot, 2);
  EXPECT_EQ(r.attempt, 2);
  Fixture second(small(4), r);
  double u = 0;
  second.s->start(u);
  second.show_trial(u);
  EXPECT_EQ(second.s->screen().trial, 2);
  EXPECT_EQ(second.s->screen().attempt, 2);
  EXPECT_EQ(second.s->screen().slot, 2);
  EXPECT_EQ(second.s->screen().trials_remaining, 3);
}

TEST(TrialScheduler, PlanExhaustedEndsAborted) {
  StudyConfig c = small(1);
  MemoryLog log;
  auto plan = *make_study_plan(c, ids(), 3);  // 3 slots
  TrialScheduler s(c, plan, log);
  double t = 0;
  s.start(t);
  s.proceed(t);
  for (int k = 0; k < 3; ++k) {
    t += 1;
    s.update(t);
    s.frame_presented(t, 1.0 / 60);
    t += 10;
    s.update(t);
  }
  t += 1;
  s.update(t);
  EXPECT_TRUE(s.finished());
  EXPECT_EQ(s.final_status(), plm::schema::SessionStatus::aborted);
  EXPECT_EQ(log.attempts.size(), 3u);
}

// Issue 13: the participant form comes first when asked for, a pause there
// returns to it, and completing it logs an event and shows the instructions.
TEST(TrialScheduler, ParticipantFormComesFirstAndPauseReturnsToIt) {
  Fixture f(small(2));
  double t = 0;
  f.s->start(t, /*participant_form=*/true);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::form);
  EXPECT_EQ(f.s->screen().text, f.config.texts.form);
  f.s->proceed(0.5);  // a key that is not the form's does not skip it
  f.s->select(0, 0.6, InputMethod::mouse);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::form);
  f.s->pause(1);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::paused);
  f.s->resume(2);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::form);
  f.s->form_done(3);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::instructions);
  EXPECT_EQ(f.log.events.back().kind, "participant_form");
  f.s->form_done(4);  // only once
  EXPECT_EQ(f.s->screen().kind, ScreenKind::instructions);
  // Abort from the form ends the session aborted, with no attempt.
  Fixture g(small(2));
  g.s->start(0, true);
  g.s->abort(1, "quit");
  EXPECT_EQ(g.s->final_status(), plm::schema::SessionStatus::aborted);
  EXPECT_TRUE(g.log.attempts.empty());
}

// A practice explanation between the instructions and the first practice
// trial when texts.practice is set; none without practice trials.
TEST(TrialScheduler, PracticeExplanationBeforeThePracticeTrials) {
  StudyConfig c = small(1, 2);
  c.texts.practice = "# Practice\n{remaining} trials";
  Fixture f(c);
  double t = 0;
  f.s->start(t);
  f.s->proceed(t);
  ASSERT_EQ(f.s->screen().kind, ScreenKind::practice_intro);
  EXPECT_EQ(f.s->screen().text, "# Practice\n2 trials");
  f.s->proceed(t);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::fixation);
  Fixture g([] {
    StudyConfig n = small(1);
    n.texts.practice = "unused";
    return n;
  }());
  g.s->start(0);
  g.s->proceed(0);
  EXPECT_EQ(g.s->screen().kind, ScreenKind::fixation);
}

// Break screens after every N answered real trials (not after timeouts,
// practice trials or the last trial); a key or click ends them.
TEST(TrialScheduler, BreakScreenEveryNAnsweredTrials) {
  StudyConfig c = small(5, 1);
  c.break_every_trials = 2;
  c.texts.break_text = "{done} of {total}, {remaining} to go";
  Fixture f(c);
  double t = 0;
  f.s->start(t);
  std::vector<std::string> breaks;
  auto answer = [&] {
    f.show_trial(t);
    f.s->select(0, t + 0.2, InputMethod::mouse);
    f.s->select(1, t + 0.4, InputMethod::mouse);
    t += 0.5;
    if (f.s->screen().kind == ScreenKind::break_screen) {
      breaks.push_back(f.s->screen().text);
      f.s->pause(t);  // a pause on the break returns to it
      f.s->resume(t + 1);
      EXPECT_EQ(f.s->screen().kind, ScreenKind::break_screen);
      f.s->proceed(t + 2);
      t += 2;
    }
  };
  answer();  // practice: no break
  answer();
  // A timeout of the second real trial: no break either.
  f.show_trial(t);
  t += c.time_limit_s;
  f.s->update(t);
  EXPECT_EQ(f.s->screen().kind, ScreenKind::fixation);
  for (int i = 0; i < 4; ++i) answer();
  EXPECT_EQ(f.s->final_status(), plm::schema::SessionStatus::completed);
  EXPECT_EQ(breaks, (std::vector<std::string>{"2 of 5, 3 to go", "4 of 5, 1 to go"}));
}
