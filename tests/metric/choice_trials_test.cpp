// The tidy trial CSV as the choice fit reads it: answered, non-practice rows
// only, RFC 4180 quoting, and every broken row refused with its line.
#include <gtest/gtest.h>

#include "metric/choice_trials.h"

namespace {

const std::string kHeader =
    "session_uuid,participant,trial,attempt,outcome,top_left,top_right,bottom_left,bottom_right,"
    "chosen_1,chosen_2,rt_ms,first_click_ms,dropped_frames,practice,session_status,input_method\n";

std::string row(const std::string& outcome, const std::string& walkers, const std::string& chosen,
                const std::string& practice = "0", const std::string& participant = "P1") {
  return "u1," + participant + ",1,1," + outcome + "," + walkers + "," + chosen + ",1500.0,900.0,0," + practice +
         ",completed,mouse\n";
}

TEST(ChoiceTrials, ReadsAnsweredRowsAndSkipsTimeoutsAndPractice) {
  const std::string text = kHeader + row("answered", "M1,M2,F1,F2", "F2,M2") + row("timeout", "M1,M2,F1,F3", ",") +
                           row("answered", "M1,M2,F1,F3", "M1,M2", "1") +
                           row("answered", "M3,\"M4\",F1,F2", "M3,F1", "0", "\"P,2\"");
  auto t = plm::parse_choice_trials(text, "t.csv");
  ASSERT_TRUE(t.ok()) << t.error().to_string();
  ASSERT_EQ(t->trials.size(), 2u);
  EXPECT_EQ(t->skipped_unanswered, 1);
  EXPECT_EQ(t->skipped_practice, 1);
  // Positions: 0 M1, 1 M2, 2 F1, 3 F2; chosen F2 and M2 = positions 1 and 3 = pair index 4.
  EXPECT_EQ(t->trials[0].chosen, 4);
  EXPECT_EQ(t->trials[1].chosen, 1);  // M3 (0) and F1 (2)
  EXPECT_EQ(t->participants, (std::vector<std::string>{"P1", "P,2"}));
  EXPECT_EQ(t->walkers[t->trials[1].walkers[1]], "M4");
  const plm::PairCounts c = plm::count_pairs(*t);
  int shown = 0, chosen = 0;
  for (size_t p = 0; p < c.pairs.size(); ++p) shown += c.shown[p], chosen += c.chosen[p];
  EXPECT_EQ(shown, 12);
  EXPECT_EQ(chosen, 2);
}

TEST(ChoiceTrials, BrokenInputNamesFileAndLine) {
  struct Case { std::string text, where, what; };
  const std::vector<Case> cases = {
      {"", "line 1", "header"},
      {"a,b,c\n", "line 1", "header"},
      {"session_uuid,participant,trial,attempt,outcome,top_left,top_right,bottom_left,bottom_right,chosen_2,chosen_1,"
       "rt_ms,first_click_ms,dropped_frames\n",
       "line 1", "column 10"},
      {kHeader + row("answered", "M1,M2,F1,F2", "M1,M2") + row("answered", "M1,M1,F1,F2", "M1,F1"), "line 3",
       "shown twice"},
      {kHeader + row("answered", "M1,M2,F1,F2", "M1,F7"), "line 2", "not one of the four"},
      {kHeader + row("answered", "M1,M2,F1,F2", "M1,M1"), "line 2", "same walker"},
      {kHeader + row("answered", "M1,M2,F1,F2", "M1,"), "line 2", "chosen_2"},
      {kHeader + row("maybe", "M1,M2,F1,F2", "M1,M2"), "line 2", "outcome"},
      {kHeader + row("answered", "M1,M2,F1,F2", "M1,M2", "yes"), "line 2", "practice"},
      {kHeader + "u1,P1,1,1,answered,M1,M2\n", "line 2", "fields"},
      {kHeader + "u1,\"P1,1,1,answered,M1,M2,F1,F2,M1,M2,1,1,0,0,completed,mouse\n", "line 2", "unterminated"},
      {kHeader + row("answered", "M1,,F1,F2", "M1,F1"), "line 2", "empty top_right"},
      {kHeader + row("timeout", "M1,M2,F1,F2", ","), "", "no answered"},
  };
  for (const Case& c : cases) {
    auto t = plm::parse_choice_trials(c.text, "t.csv");
    ASSERT_FALSE(t.ok()) << c.text;
    EXPECT_EQ(t.error().file, "t.csv");
    EXPECT_EQ(t.error().where, c.where) << t.error().to_string();
    EXPECT_NE(t.error().message.find(c.what), std::string::npos) << t.error().to_string();
  }
  auto missing = plm::load_choice_trials("/nonexistent/trials.csv");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().to_string().find("/nonexistent/trials.csv"), std::string::npos);
}

TEST(ChoiceTrials, ReindexingRefusesWalkersOutsideTheSet) {
  auto t = plm::parse_choice_trials(kHeader + row("answered", "M1,M2,F1,X9", "M1,M2"), "t.csv");
  ASSERT_TRUE(t.ok());
  auto bad = plm::reindex_walkers(*t, {"M1", "M2", "F1"}, "t.csv");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("X9"), std::string::npos);
  auto good = plm::reindex_walkers(*t, {"F1", "X9", "M2", "M1"}, "t.csv");
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(good->trials[0].walkers, (std::array<int, 4>{3, 2, 0, 1}));
}

}  // namespace
