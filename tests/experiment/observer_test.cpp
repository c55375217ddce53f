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
#include "stimuli/procedural_walker.h"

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

// A small hand-made set (no clips): six walkers whose 2-D style vectors put
// them at known places, for tests that must not move when default21 does.
plm::StimulusSet small_set() {
  plm::StimulusSet s;
  s.name = "small";
  s.style_names = {"x", "y"};
  const double xy[6][2] = {{0, 0}, {1, 0}, {0, 2}, {3, 1}, {2, 3}, {4, 4}};
  for (int i = 0; i < 6; ++i) {
    plm::Walker w;
    w.id = std::string(1, char('A' + i));
    w.style = {xy[i][0], xy[i][1]};
    s.walkers.push_back(w);
  }
  return s;
}

// The observer's answers over `trials` trials cycling through fixed
// quadruples: "T" for a timeout, else the two positions clicked and the
// response time in ms.
std::string transcript(SimulatedObserver& o, int trials) {
  static const std::array<std::string, 4> quads[3] = {
      {"A", "B", "C", "D"}, {"F", "C", "E", "A"}, {"B", "D", "F", "E"}};
  std::string out;
  for (int i = 0; i < trials; ++i) {
    ObserverResponse r = o.respond(quads[i % 3], 3.0);
    if (r.timeout) out += "T ";
    else out += std::to_string(r.first) + std::to_string(r.second) + ":" +
                std::to_string(std::lround(1000 * r.second_click_s)) + " ";
  }
  return out;
}

// Four walkers with a planted truth whose six distances have mean 1, so the
// observer's scaling leaves them as written: AB 0.5, AC 0.8, AD 1.0, BC 1.1,
// BD 1.2, CD 1.4 (in the observer's pair order for the screen A, B, C, D).
const double kFourTruth[6] = {0.5, 0.8, 1.0, 1.1, 1.2, 1.4};

plm::StimulusSet four_set() {
  plm::StimulusSet s = small_set();
  s.walkers.resize(4);
  return s;
}

std::string four_truth_file() {
  std::vector<std::vector<double>> d(4, std::vector<double>(4, 0.0));
  int p = 0;
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) d[a][b] = d[b][a] = kFourTruth[p++];
  return write("four-truth.json", nlohmann::json{{"walkers", {"A", "B", "C", "D"}}, {"difference", d}}.dump());
}

SimulatedObserver four_observer(const nlohmann::json& keys) {
  nlohmann::json j = {{"truth", {{"kind", "matrix"}, {"path", four_truth_file()}}}, {"timeout_rate", 0}, {"seed", 21}};
  j.update(keys);
  auto c = observer_config_from_json(j, "obs.json");
  EXPECT_TRUE(c.ok()) << c.error().to_string();
  auto o = SimulatedObserver::create(*c, four_set(), 0);
  EXPECT_TRUE(o.ok()) << o.error().to_string();
  return std::move(o).value();
}

// How often each walker pair (kFourTruth order) was chosen over `trials`
// trials; the screen order of the four walkers rotates so positions matter.
std::array<int, 6> pair_counts(SimulatedObserver& o, int trials) {
  std::array<std::string, 4> w{"A", "B", "C", "D"};
  std::array<int, 6> n{};
  for (int t = 0; t < trials; ++t) {
    std::rotate(w.begin(), w.begin() + 1, w.end());
    ObserverResponse r = o.respond(w, 100.0);
    if (r.timeout) continue;
    int a = w[size_t(r.first)][0] - 'A', b = w[size_t(r.second)][0] - 'A';
    if (a > b) std::swap(a, b);
    static const int index[4][4] = {{-1, 0, 1, 2}, {0, -1, 3, 4}, {1, 3, -1, 5}, {2, 4, 5, -1}};
    ++n[size_t(index[a][b])];
  }
  return n;
}

// The choice probabilities the softmax rule promises: (1 - lapse) softmax(-d/T) + lapse/6.
std::array<double, 6> softmax_probabilities(double temperature, double lapse) {
  std::array<double, 6> p{};
  double sum = 0;
  for (int k = 0; k < 6; ++k) sum += p[k] = std::exp(-kFourTruth[k] / temperature);
  for (double& x : p) x = (1 - lapse) * x / sum + lapse / 6;
  return p;
}

double chi_square(const std::array<int, 6>& n, const std::array<double, 6>& p) {
  double total = 0, chi = 0;
  for (int x : n) total += x;
  for (int k = 0; k < 6; ++k) chi += (n[k] - total * p[k]) * (n[k] - total * p[k]) / (total * p[k]);
  return chi;
}

// chi-square with 5 degrees of freedom exceeds this with probability 0.001.
constexpr double kChi5At001 = 20.515;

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

// The observer's own style truth on default21 puts F1 with the male walkers
// and M14 with the female ones (docs/plm-stimuli.md); every other walker is
// nearer its own group.
TEST(SimulatedObserver, StyleTruthPlacesF1AndM14WithTheOtherGroup) {
  auto o = *SimulatedObserver::create(ObserverConfig{}, set21(), 0);
  for (const plm::Walker& w : set21().walkers) {
    double to[2] = {0, 0};  // mean distance to the other males, females
    int count[2] = {0, 0};
    for (const plm::Walker& v : set21().walkers) {
      if (v.id == w.id) continue;
      const int g = v.label == "male" ? 0 : 1;
      to[g] += o.truth(w.id, v.id), ++count[g];
    }
    const double male = to[0] / count[0], female = to[1] / count[1];
    const bool nearer_males = male < female;
    const bool against_label = w.id == "F1" || w.id == "M14";
    EXPECT_EQ(nearer_males, (w.label == "male") != against_label)
        << w.id << ": to males " << male << ", to females " << female;
  }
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
  EXPECT_EQ(f(R"({"truth": {"kind": "style"}, "lapse_rate": "x"})"), "o.json:key lapse_rate: expected a number, found the string \"x\"");
  EXPECT_EQ(f(R"({"truth": {"kind": "style"}, "lapse_rate": 1.5})"), "o.json:key lapse_rate: expected a number in [0, 1]");
  EXPECT_EQ(f(R"({"truth": {"kind": "style"}, "noise": 1})"), "o.json:key noise: unknown key");
  EXPECT_EQ(f(R"({"truth": {"kind": "style", "pth": "x"}})"), "o.json:key truth.pth: unknown key");
  EXPECT_EQ(f(R"({"truth": {"kind": "matrix"}})"), "o.json:key truth.path: missing (truth kind matrix needs a file)");
  EXPECT_EQ(f(R"({"truth": "style"})"), "o.json:key truth: expected an object, found the string \"style\"");
  EXPECT_EQ(f(R"({"noise_sd": 0.1})").substr(0, 15), "o.json:key trut");
  EXPECT_EQ(f(R"({"truth": {"kind": "style"}, "seed": 1.5})"), "o.json:key seed: expected an integer or null, found 1.5");
}

TEST(SimulatedObserver, ShippedObserversLoad) {
  for (const char* name : {"default21-style-observer.json", "default21-style-low-noise-observer.json"}) {
    auto c = load_observer_config(std::string(PLM_SOURCE_DIR) + "/experiment/observers/" + name);
    ASSERT_TRUE(c.ok()) << c.error().to_string();
    EXPECT_TRUE(SimulatedObserver::create(*c, set21(), 1).ok()) << name;
  }
}

// The argmin observer's answers, recorded before the choice rule existed: a
// fixed seed must keep giving the same sessions.
TEST(SimulatedObserver, ArgminAnswersAreUnchanged) {
  ObserverConfig c;
  c.noise_sd = 0.3;
  c.lapse_rate = 0.1;
  c.timeout_rate = 0.1;
  c.seed = 11;
  auto o = SimulatedObserver::create(c, small_set(), 0);
  ASSERT_TRUE(o.ok()) << o.error().to_string();
  EXPECT_EQ(transcript(*o, 40),
            "01:2322 20:2000 31:1966 10:833 T 32:1578 10:1966 T 31:1750 32:1938 12:2177 T T 31:2107 30:1680 "
            "01:1953 13:1160 02:2159 02:1683 31:1363 21:1440 T 21:1888 10:1995 12:1959 T T 01:1365 02:1778 "
            "21:1828 10:2036 T T T 12:1696 31:2019 01:2181 13:1000 13:2361 02:2767 ");
}

TEST(SimulatedObserver, ArgminIsTheDefaultRuleAndIgnoresTheTemperature) {
  // The same answers through an observer file: without choice_rule, with it
  // spelled out, and with a temperature that argmin does not use.
  auto transcript_of = [](nlohmann::json j) {
    nlohmann::json base = {{"truth", {{"kind", "style"}}}, {"noise_sd", 0.3}, {"lapse_rate", 0.1},
                           {"timeout_rate", 0.1}, {"seed", 11}};
    base.update(j);
    auto c = observer_config_from_json(base, "obs.json");
    EXPECT_TRUE(c.ok()) << c.error().to_string();
    auto o = *SimulatedObserver::create(*c, small_set(), 0);
    return transcript(o, 40);
  };
  ObserverConfig c;
  c.noise_sd = 0.3, c.lapse_rate = 0.1, c.timeout_rate = 0.1, c.seed = 11;
  auto direct = *SimulatedObserver::create(c, small_set(), 0);
  const std::string expected = transcript(direct, 40);
  EXPECT_EQ(transcript_of(nlohmann::json::object()), expected);
  EXPECT_EQ(transcript_of({{"choice_rule", "argmin"}}), expected);
  EXPECT_EQ(transcript_of({{"choice_rule", "argmin"}, {"temperature", 5.0}}), expected);
}

TEST(SimulatedObserver, SoftmaxChoiceFrequenciesMatchTheSoftmaxProbabilities) {
  const int trials = 20000;
  // T = 0.3 and 10 % lapses: every pair is chosen often enough for chi-square.
  auto o = four_observer({{"choice_rule", "softmax"}, {"temperature", 0.3}, {"lapse_rate", 0.1}});
  const std::array<int, 6> n = pair_counts(o, trials);
  EXPECT_LT(chi_square(n, softmax_probabilities(0.3, 0.1)), kChi5At001)
      << n[0] << " " << n[1] << " " << n[2] << " " << n[3] << " " << n[4] << " " << n[5];
  // Negative controls: the same counts against a wrong temperature, and an
  // argmin observer's counts against these probabilities, fail the bound.
  EXPECT_GT(chi_square(n, softmax_probabilities(0.6, 0.1)), 10 * kChi5At001);
  EXPECT_GT(chi_square(n, softmax_probabilities(0.15, 0.1)), 10 * kChi5At001);
  auto argmin = four_observer({{"noise_sd", 0.3}, {"lapse_rate", 0.1}});
  EXPECT_GT(chi_square(pair_counts(argmin, trials), softmax_probabilities(0.3, 0.1)), 10 * kChi5At001);
}

TEST(SimulatedObserver, SoftmaxTemperatureLimits) {
  // Small T: the closest pair (A, B) nearly always; lapses still pick at random.
  auto cold = four_observer({{"choice_rule", "softmax"}, {"temperature", 0.01}, {"lapse_rate", 0}});
  std::array<int, 6> n = pair_counts(cold, 2000);
  EXPECT_GE(n[0], 1998);
  auto cold_lapsing = four_observer({{"choice_rule", "softmax"}, {"temperature", 0.01}, {"lapse_rate", 0.3}});
  n = pair_counts(cold_lapsing, 6000);
  EXPECT_NEAR(n[0] / 6000.0, 0.7 + 0.3 / 6, 0.02);
  // Large T: every pair alike.
  auto hot = four_observer({{"choice_rule", "softmax"}, {"temperature", 1000}, {"lapse_rate", 0}});
  n = pair_counts(hot, 12000);
  EXPECT_LT(chi_square(n, {1. / 6, 1. / 6, 1. / 6, 1. / 6, 1. / 6, 1. / 6}), kChi5At001);
}

TEST(SimulatedObserver, SoftmaxKeepsTheRandomStreamAlignedAcrossTrials) {
  // The response times come from the same stream whatever pair is chosen:
  // observers differing only in temperature and lapses click at the same times.
  auto a = four_observer({{"choice_rule", "softmax"}, {"temperature", 0.01}, {"lapse_rate", 0}});
  auto b = four_observer({{"choice_rule", "softmax"}, {"temperature", 5.0}, {"lapse_rate", 0.5}});
  int differ = 0;
  for (int t = 0; t < 200; ++t) {
    auto ra = a.respond({"A", "B", "C", "D"}, 100), rb = b.respond({"A", "B", "C", "D"}, 100);
    EXPECT_EQ(ra.second_click_s, rb.second_click_s) << t;
    differ += std::min(ra.first, ra.second) != std::min(rb.first, rb.second) ||
              std::max(ra.first, ra.second) != std::max(rb.first, rb.second);
  }
  EXPECT_GT(differ, 50);  // the choices themselves do differ
}

TEST(SimulatedObserver, ChoiceRuleKeysAreCheckedAndRoundTrip) {
  auto f = [](const std::string& text) {
    auto r = observer_config_from_json(nlohmann::json::parse(text), "o.json");
    return r.ok() ? std::string("ok") : r.error().to_string();
  };
  EXPECT_EQ(f(R"({"truth": {"kind": "style"}, "choice_rule": "softmax"})"), "ok");
  EXPECT_EQ(f(R"({"truth": {"kind": "style"}, "choice_rule": "probit"})"),
            "o.json:key choice_rule: expected \"argmin\" or \"softmax\"");
  EXPECT_EQ(f(R"({"truth": {"kind": "style"}, "choice_rule": 1})"), "o.json:key choice_rule: expected a string, found 1");
  EXPECT_EQ(f(R"({"truth": {"kind": "style"}, "choice_rule": "softmax", "temperature": 0})"),
            "o.json:key temperature: must be above 0");
  EXPECT_EQ(f(R"({"truth": {"kind": "style"}, "choice_rule": "softmax", "temperature": -0.1})"),
            "o.json:key temperature: expected a number in [0, 1000]");
  EXPECT_EQ(f(R"({"truth": {"kind": "style"}, "temperature": "warm"})"), "o.json:key temperature: expected a number, found the string \"warm\"");
  // Non-finite temperatures cannot come from a file, but can from code.
  for (double t : {HUGE_VAL, std::nan("")}) {
    auto r = observer_config_from_json(nlohmann::json{{"truth", {{"kind", "style"}}}, {"temperature", t}}, "o.json");
    ASSERT_FALSE(r.ok()) << t;
    EXPECT_EQ(r.error().to_string(), "o.json:key temperature: expected a number in [0, 1000]");
  }

  auto c = observer_config_from_json(
      nlohmann::json::parse(R"({"truth": {"kind": "style"}, "choice_rule": "softmax", "temperature": 0.25})"), "o.json");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->choice_rule, ChoiceRule::softmax);
  EXPECT_EQ(c->temperature, 0.25);
  nlohmann::json j = to_json(*c);
  EXPECT_EQ(j["choice_rule"], "softmax");
  EXPECT_EQ(j["temperature"], 0.25);
  auto back = observer_config_from_json(j, "o.json");
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_EQ(back->choice_rule, ChoiceRule::softmax);
  EXPECT_EQ(back->temperature, 0.25);
  EXPECT_EQ(to_json(*back), j);
  EXPECT_EQ(to_json(ObserverConfig{})["choice_rule"], "argmin");
}

TEST(SimulatedObserver, SoftmaxE2eObserverIsTheMetricObserverWithTheChoiceRule) {
  const std::string dir = std::string(PLM_SOURCE_DIR) + "/tests/e2e/data/";
  auto soft = load_observer_config(dir + "truth-softmax-observer.json");
  auto argmin = load_observer_config(dir + "truth-metric-observer.json");
  ASSERT_TRUE(soft.ok()) << soft.error().to_string();
  ASSERT_TRUE(argmin.ok()) << argmin.error().to_string();
  EXPECT_EQ(soft->choice_rule, ChoiceRule::softmax);
  EXPECT_EQ(soft->temperature, 0.1);
  EXPECT_EQ(soft->truth_kind, TruthKind::metric);
  EXPECT_EQ(soft->truth_path, "truth-angles-manhattan-metric.json");
  nlohmann::json a = to_json(*soft), b = to_json(*argmin);
  for (auto* j : {&a, &b})
    for (const char* key : {"choice_rule", "temperature", "noise_sd"}) j->erase(key);
  EXPECT_EQ(a, b);
}
