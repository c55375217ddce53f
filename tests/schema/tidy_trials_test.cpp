// The tidy trial table of a session (schema/tidy_trials.h): the contract's
// columns, RFC 4180 quoting, empty times on a timeout, and the demographic
// columns appended after the contract's, in the order first seen.
#include "schema/tidy_trials.h"

#include <gtest/gtest.h>

#include <sstream>

using namespace plm::schema;

namespace {

SessionInfo session(const std::string& uuid, const std::string& participant, const std::string& demographics) {
  SessionInfo s;
  s.uuid = uuid;
  s.participant = participant;
  s.status = SessionStatus::completed;
  s.demographics_json = demographics;
  return s;
}

AttemptRecord attempt(int trial, int number, Outcome o) {
  AttemptRecord a;
  a.trial = trial;
  a.attempt = number;
  a.walkers = {"M1", "M2", "F1", "F2"};
  a.outcome = o;
  a.frames_dropped = 1;
  if (o == Outcome::answered) {
    a.chosen_1 = "F1";
    a.chosen_2 = "M2";
    a.first_click_s = 0.8125;
    a.second_click_s = 1.5;
    a.input_method = "mouse";
  } else {
    a.first_click_s = 0.25;  // a click before the limit ran out: still no response
  }
  return a;
}

std::vector<std::string> rows(const std::string& csv) {
  std::vector<std::string> r;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) r.push_back(line);
  return r;
}

}  // namespace

TEST(TidyTrials, OneSessionWithItsDemographicsAfterTheContractColumns) {
  const SessionInfo s = session("u-1", "Jürgen, \"J\"", R"({"age":34,"gender":"female","note":"a, b","x":null})");
  const std::string csv = tidy_session_csv(s, {attempt(1, 1, Outcome::timeout), attempt(1, 2, Outcome::answered)});
  const auto r = rows(csv);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0], std::string(kTidyColumns) + ",practice,session_status,input_method,demo_age,demo_gender,demo_note,demo_x");
  EXPECT_EQ(r[1], "u-1,\"Jürgen, \"\"J\"\"\",1,1,timeout,M1,M2,F1,F2,,,,,1,0,completed,,34,female,\"a, b\",");
  EXPECT_EQ(r[2], "u-1,\"Jürgen, \"\"J\"\"\",1,2,answered,M1,M2,F1,F2,F1,M2,1500.0,812.5,1,0,completed,mouse,34,female,\"a, b\",");
}

TEST(TidyTrials, WithoutDemographicsTheHeaderIsTheContractsAlone) {
  for (const std::string none : {"", "not json", "[1,2]"}) {
    const auto r = rows(tidy_session_csv(session("u", "P", none), {attempt(1, 1, Outcome::answered)}));
    EXPECT_EQ(r[0], std::string(kTidyColumns) + ",practice,session_status,input_method") << none;
  }
}

TEST(TidyTrials, FieldsOfSeveralSessionsInTheOrderFirstSeen) {
  const SessionInfo a = session("a", "A", R"({"age":20,"vision":"normal"})");
  const SessionInfo b = session("b", "B", R"({"handedness":"left","age":30.5})");
  const SessionInfo c = session("c", "C", "");
  EXPECT_EQ(demographic_fields({&a, &b, &c}), (std::vector<std::string>{"age", "vision", "handedness"}));
  TidyTable t(demographic_fields({&a, &b, &c}));
  std::string out = t.header();
  TidyAttempt row;
  row.trial = 1;
  row.attempt = 1;
  row.walkers = {"M1", "M2", "F1", "F2"};
  row.chosen_1 = "M1";
  row.chosen_2 = "F2";
  for (const SessionInfo* s : {&a, &b, &c}) {
    t.begin_session(*s);
    t.append(out, row);
  }
  const auto r = rows(out);
  ASSERT_EQ(r.size(), 4u);
  auto ends = [](const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
  };
  EXPECT_TRUE(ends(r[0], ",input_method,demo_age,demo_vision,demo_handedness")) << r[0];
  EXPECT_TRUE(ends(r[1], ",completed,,20,normal,")) << r[1];
  EXPECT_TRUE(ends(r[2], ",completed,,30.5,,left")) << r[2];
  EXPECT_TRUE(ends(r[3], ",completed,,,,")) << r[3];
}
