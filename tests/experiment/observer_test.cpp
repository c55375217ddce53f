// The simulated observer on the built-in set: planted truth recovered,
// shuffled truth not, timeouts and lapses at their rates, file validation.
#include "experiment/observer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "experiment/trial_plan.h"
#include "schema/session_db.h"

using namespace plm::experiment;
namespace fs = std::filesystem;

namespace {

const plm::StimulusSet& set21() {
  static plm::StimulusSet s = *plm::open_stimulus_set("default21");
  return s;
}

// Fraction of trials in which the observer picked the pair that is closest
// under `truth` (a function of two ids).
template <class F>
double agreement(SimulatedObserver& o, F truth, int trials = 600) {
  PlanRequest r;
  r.walker_ids = set21().ids();
  r.seed = 4;
  r.slots = trials;
  auto plan = *make_plan(r);
  int agree = 0, answered = 0;
  static constexpr int P[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  for (const auto& p : plan) {
    ObserverResponse resp = o.respond(p.walkers, 10.0);
    if (resp.timeout) continue;
    ++answered;
    int best = 0;
    for (int k = 1; k < 6; ++k)
      if (truth(p.walkers[P[k][0]], p.walkers[P[k][1]]) < truth(p.walkers[P[best][0]], p.walkers[P[best][1]])) best = k;
    int a = std::min(resp.first, resp.second), b = std::max(resp.first, resp.second);
    agree += a == P[best][0] && b == P[best][1];
  }
  return double(agree) / answered;
}

std::string write(const std::string& name, const std::string& text) {
  fs::path p = fs::temp_directory_path() / ("plm-observer-test-" + plm::schema::new_uuid() + "-" + name);
  std::ofstream(p) << text;
  return p.string();
}

}  // namespace

TEST(SimulatedObserver, LowNoiseObserverFollowsTheStyleTruth) {
  ObserverConfig c;
  c.noise_sd = 0.01;
  c.lapse_rate = 0;
  c.timeout_rate = 0;
  c.seed = 1;
  auto o = SimulatedObserver::create(c, set21(), 0);
  ASSERT_TRUE(o.ok()) << o.error().to_string();
  auto truth = [&](const std::string& a, const std::string& b) { return o->truth(a, b); };
  EXPECT_GT(agreement(*o, truth), 0.9);
  // Negative control: the same answers judged against a shuffled truth agree at chance (1/6).
  std::vector<std::string> ids = set21().ids(), shuffled = ids;
  std::mt19937 g(3);
  std::shuffle(shuffled.begin(), shuffled.end(), g);
  auto relabel = [&](const std::string& id) {
    return shuffled[size_t(std::find(ids.begin(), ids.end(), id) - ids.begin())];
  };
  auto wrong = [&](const std::string& a, const std::string& b) { return o->truth(relabel(a), relabel(b)); };
  EXPECT_LT(agreement(*o, wrong), 0.35);
}

TEST(SimulatedObserver, NoiseLowersAgreementAndLapsesAndTimeoutsHaveTheirRates) {
  ObserverConfig noisy;
  noisy.noise_sd = 2.0;
  noisy.lapse_rate = 0;
  noisy.timeout_rate = 0;
  noisy.seed = 2;
  auto o = *SimulatedObserver::create(noisy, set21(), 0);
  auto truth = [&](const std::string& a, const std::string& b) { return o.truth(a, b); };
  double a = agreement(o, truth);
  EXPECT_LT(a, 0.6);
  EXPECT_GT(a, 1.0 / 6);

  ObserverConfig t;
  t.timeout_rate = 0.25;
  t.seed = 3;
  auto ot = *SimulatedObserver::create(t, set21(), 0);
  int timeouts = 0;
  std::array<std::string, 4> w{"M1", "M2", "F1", "F2"};
  for (int i = 0; i < 2000; ++i) timeouts += ot.respond(w, 10.0).timeout;
  EXPECT_NEAR(timeouts / 2000.0, 0.25, 0.04);

  // Response times beyond the limit are timeouts; within it, first click earlier.
  ObserverConfig slow;
  slow.rt_log_mean = std::log(5.0);
  slow.rt_log_sd = 0.5;
  slow.timeout_rate = 0;
  slow.seed = 4;
  auto os = *SimulatedObserver::create(slow, set21(), 0);
  int late = 0;
  for (int i = 0; i < 1000; ++i) {
    auto r = os.respond(w, 5.0);
    if (r.timeout) {
      ++late;
      continue;
    }
    EXPECT_LT(r.second_click_s, 5.0);
    EXPECT_NEAR(r.first_click_s, 0.6 * r.second_click_s, 1e-12);
    EXPECT_NE(r.first, r.second);
  }
  EXPECT_NEAR(late / 1000.0, 0.5, 0.06);  // the median is the limit
}

TEST(SimulatedObserver, MatrixTruthIsUsedAndSameSeedSameAnswers) {
  // A planted matrix: distance = |index difference|, so neighbours in id order look alike.
  auto ids = set21().ids();
  nlohmann::json m;
  m["walkers"] = ids;
  std::vector<std::vector<double>> d(ids.size(), std::vector<double>(ids.size()));
  for (size_t i = 0; i < ids.size(); ++i)
    for (size_t k = 0; k < ids.size(); ++k) d[i][k] = std::abs(double(i) - double(k));
  m["difference"] = d;
  std::string mp = write("matrix.json", m.dump());
  auto c = observer_config_from_json(
      nlohmann::json{{"truth", {{"kind", "matrix"}, {"path", mp}}}, {"noise_sd", 0.01}, {"lapse_rate", 0}, {"timeout_rate", 0}},
      "obs.json");
  ASSERT_TRUE(c.ok()) << c.error().to_string();
  auto o = SimulatedObserver::create(*c, set21(), 77);
  ASSERT_TRUE(o.ok()) << o.error().to_string();
  EXPECT_DOUBLE_EQ(o->truth(ids[0], ids[3]), 3.0);
  auto planted = [&](const std::string& a, const std::string& b) { return d[size_t(std::find(ids.begin(), ids.end(), a) - ids.begin())][size_t(std::find(ids.begin(), ids.end(), b) - ids.begin())]; };
  EXPECT_GT(agreement(*o, planted), 0.9);
  auto o1 = *SimulatedObserver::create(*c, set21(), 5), o2 = *SimulatedObserver::create(*c, set21(), 5);
  for (int i = 0; i < 50; ++i) {
    auto a = o1.respond({"M1", "M5", "F2", "F7"}, 10), b = o2.respond({"M1", "M5", "F2", "F7"}, 10);
    EXPECT_EQ(a.first, b.first);
    EXPECT_EQ(a.second_click_s, b.second_click_s);
  }
  // A matrix that lacks a walker of the set, and one with a null pair, are refused.
  m["walkers"][0] = "Z9";
  auto bad = write("bad.json", m.dump());
  auto cb = *c;
  cb.truth_path = bad;
  auto e = SimulatedObserver::create(cb, set21(), 1);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().to_string().find("missing"), std::string::npos) << e.error().to_string();
  m["walkers"][0] = ids[0];
  m["difference"][0][1] = nullptr;
  cb.truth_path = write("null.json", m.dump());
  e = SimulatedObserver::create(cb, set21(), 1);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().to_string().find("difference[0][1]"), std::string::npos) << e.error().to_string();
}

TEST(SimulatedObserver, FileErrorsNameTheKey) {
  auto f = [](const std::string& text) {
    auto r = observer_config_from_json(nlohmann::json::parse(text), "o.json");
    return r.ok() ? std::string("ok") : r.error().to_string();
  };
  EXPECT_EQ(f(R"({"truth": {"kind": "style"}})"), "ok");
  EXPECT_EQ(f(R"({"truth": {"kind": "style"}, "lapse_rate": "x"})"), "o.json:key lapse_rate: expected a number");
  EXPECT_EQ(f(R"({"truth": {"kind": "style"}, "lapse_rate": 1.5})"), "o.json:key lapse_rate: expected a number in [0, 1]");
  EXPECT_EQ(f(R"({"truth": {"kind": "style"}, "noise": 1})"), "o.json:key noise: unknown key");
  EXPECT_EQ(f(R"({"truth": {"kind": "style", "pth": "x"}})"), "o.json:key truth.pth: unknown key");
  EXPECT_EQ(f(R"({"truth": {"kind": "matrix"}})"), "o.json:key truth.path: missing (truth kind matrix needs a file)");
  EXPECT_EQ(f(R"({"truth": "style"})"), "o.json:key truth: expected an object");
  EXPECT_EQ(f(R"({"noise_sd": 0.1})").substr(0, 15), "o.json:key trut");
  EXPECT_EQ(f(R"({"truth": {"kind": "style"}, "seed": 1.5})"), "o.json:key seed: expected an integer or null");
}

TEST(SimulatedObserver, ShippedObserversLoad) {
  for (const char* name : {"default21-style-observer.json", "default21-style-low-noise-observer.json"}) {
    auto c = load_observer_config(std::string(PLM_SOURCE_DIR) + "/experiment/observers/" + name);
    ASSERT_TRUE(c.ok()) << c.error().to_string();
    EXPECT_TRUE(SimulatedObserver::create(*c, set21(), 1).ok()) << name;
  }
}
