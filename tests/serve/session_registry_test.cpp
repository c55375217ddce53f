// The session registry without HTTP: one participant's concurrent starts make
// one session; different participants' files are opened in parallel (a start
// waiting on its file does not hold up another participant's).
#include "serve/session_registry.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "stimuli/procedural_walker.h"
// Last: httplib.h (through the harness) must come after every Eigen header.
#include "serve_harness.h"

namespace {

using namespace serve_test;
using plm::serve::SessionIds;
using plm::serve::SessionRegistry;
using plm::serve::StudyContext;
using Clock = std::chrono::steady_clock;

StudyContext study_in(const std::string& dir) {
  StudyContext c;
  c.set = *plm::open_stimulus_set("default21");
  c.config.seed = 11;
  c.config_path = "study.json";
  c.dir = dir;
  return c;
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

TEST(SessionRegistry, ConcurrentStartsOfOneParticipantMakeOneSession) {
  const std::string dir = temp_dir("registry-one");
  const StudyContext study = study_in(dir);
  SessionRegistry registry(study);
  std::vector<plm::serve::ApiReply> replies(8);
  std::vector<std::thread> threads;
  for (size_t k = 0; k < replies.size(); ++k)
    threads.emplace_back([&, k] { replies[k] = registry.start(SessionIds{"P1", "", ""}, {}); });
  for (auto& t : threads) t.join();
  int created = 0;
  for (const auto& r : replies) {
    ASSERT_TRUE(r.status == 201 || r.status == 200) << r.body.dump();
    created += r.status == 201;
    EXPECT_EQ(r.body["token"], replies[0].body["token"]);
  }
  EXPECT_EQ(created, 1);
  registry.stop_all();
}

// Participant A's file is write-locked by another connection, so A's start
// waits in SQLite's busy handler (up to 5 s). B's start meanwhile must not
// wait for A's: B's session starts while A's is still waiting. Serialising
// every start behind one lock (as before) fails this: B came after A's 5 s.
TEST(SessionRegistry, AStartWaitingOnItsFileDoesNotHoldUpAnotherParticipants) {
  const std::string dir = temp_dir("registry-parallel");
  const StudyContext study = study_in(dir);
  {
    SessionRegistry first(study);  // A's session, left by an earlier run of the server
    ASSERT_EQ(first.start(SessionIds{"A", "", ""}, {}).status, 201);
    first.stop_all();
  }
  sqlite3* holder = nullptr;
  ASSERT_EQ(sqlite3_open(plm::serve::session_path(dir, "A").c_str(), &holder), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(holder, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);

  SessionRegistry registry(study);
  std::atomic<bool> a_done{false};
  plm::serve::ApiReply a;
  std::thread a_thread([&] {
    a = registry.start(SessionIds{"A", "", ""}, {});
    a_done = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // A is waiting on its file by now
  const auto b_started = Clock::now();
  const plm::serve::ApiReply b = registry.start(SessionIds{"B", "", ""}, {});
  const double b_s = seconds_since(b_started);
  const bool a_was_waiting = !a_done;
  sqlite3_exec(holder, "COMMIT", nullptr, nullptr, nullptr);
  sqlite3_close(holder);
  a_thread.join();

  EXPECT_EQ(b.status, 201) << b.body.dump();
  EXPECT_TRUE(a_was_waiting) << "A's start did not wait on its locked file: the test shows nothing";
  EXPECT_LT(b_s, 2.0) << "B's start waited for A's";
  EXPECT_EQ(a.status, 200) << a.body.dump();  // resumed once the file was free
  registry.stop_all();
}

}  // namespace
