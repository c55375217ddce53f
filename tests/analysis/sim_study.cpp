#include "sim_study.h"

#include <algorithm>
#include <random>

#include <sqlite3.h>

namespace plm::analysis::testing {

Eigen::MatrixXd planted_two_groups(int n, int group_a, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 0.5);
  Eigen::MatrixXd p(n, 2);
  for (int i = 0; i < n; ++i) {
    const double cx = i < group_a ? -1.5 : 1.5;
    p(i, 0) = cx + g(rng);
    p(i, 1) = g(rng);
  }
  Eigen::MatrixXd d(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) d(i, j) = (p.row(i) - p.row(j)).norm();
  return d / (d.maxCoeff() * 1.05);
}

std::vector<Choice> simulate_choices(const Eigen::MatrixXd& planted, int participants, int trials,
                                     double noise, std::uint64_t seed, bool random_choice) {
  const int n = static_cast<int>(planted.rows());
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, noise);
  std::vector<int> ids(n);
  std::vector<Choice> out;
  for (int p = 0; p < participants; ++p)
    for (int t = 0; t < trials; ++t) {
      for (int i = 0; i < n; ++i) ids[i] = i;
      // Partial Fisher-Yates: four distinct walkers.
      for (int i = 0; i < 4; ++i) std::swap(ids[i], ids[i + rng() % (n - i)]);
      Choice c;
      c.participant = p;
      for (int i = 0; i < 4; ++i) c.shown[i] = ids[i];
      double best = 1e300;
      int pi = 0, pj = 1;
      const int pick = static_cast<int>(rng() % 6);
      int k = 0;
      for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j, ++k) {
          const double v = random_choice ? (k == pick ? 0.0 : 1.0) : planted(c.shown[i], c.shown[j]) + g(rng);
          if (v < best) best = v, pi = i, pj = j;
        }
      c.chosen_a = c.shown[pi];
      c.chosen_b = c.shown[pj];
      out.push_back(c);
    }
  return out;
}

std::string walkers_json(int n, int group_a) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) {
    if (i) s += ",";
    s += "{\"id\":\"W" + std::to_string(i) + "\",\"label\":\"" + (i < group_a ? "a" : "b") + "\"}";
  }
  return s + "]";
}

schema::SessionInfo session_info(const std::string& participant, int n_walkers, int group_a,
                                 const std::string& hash) {
  schema::SessionInfo s;
  s.uuid = schema::new_uuid();
  s.participant = participant;
  s.started_at = schema::utc_now_iso8601();
  s.status = schema::SessionStatus::running;
  s.seed = 7;
  s.design = "random";
  s.config_json = "{}";
  s.mode = "headless";
  s.observer_json = "{\"kind\":\"test\"}";
  s.software_version = "test";
  s.stimulus_set_name = "test-set";
  s.stimulus_set_hash = hash;
  s.walkers_json = walkers_json(n_walkers, group_a);
  return s;
}

std::string write_session(const std::string& path, const schema::SessionInfo& info,
                          const std::vector<Choice>& choices, int timeout_every, schema::SessionStatus status,
                          const std::vector<std::string>& ids) {
  auto id = [&](int w) { return ids.empty() ? "W" + std::to_string(w) : ids[w]; };
  std::vector<schema::PlannedScreen> plan;
  auto db = schema::SessionDb::create(path, info, plan);
  if (!db) return db.error().to_string();
  // Test fast path: the data is thrown away, so skip the per-trial fsync.
  sqlite3_exec(db->handle(), "PRAGMA synchronous=OFF", nullptr, nullptr, nullptr);
  int slot = 0;
  double clock = 0;
  for (size_t t = 0; t < choices.size(); ++t) {
    const Choice& c = choices[t];
    schema::AttemptRecord a;
    a.trial = static_cast<int>(t) + 1;
    a.attempt = 1;
    for (int i = 0; i < 4; ++i) a.walkers[i] = id(c.shown[i]);
    a.input_method = "simulated";
    a.frames_drawn = 100;
    a.ended_at = schema::utc_now_iso8601();
    if (timeout_every > 0 && (t + 1) % timeout_every == 0) {
      schema::AttemptRecord to = a;
      to.slot = slot++;
      to.outcome = schema::Outcome::timeout;
      to.onset_s = clock;
      clock += 10.5;
      auto st = db->append_attempt(to);
      if (!st) return st.error().to_string();
      a.attempt = 2;
    }
    a.slot = slot++;
    a.outcome = schema::Outcome::answered;
    a.chosen_1 = id(c.chosen_a);
    a.chosen_2 = id(c.chosen_b);
    a.onset_s = clock;
    a.first_click_s = 1.0 + 0.01 * (t % 7);
    a.second_click_s = 2.0 + 0.25 * (t % 13);
    a.frames_dropped = static_cast<int>(t % 3 == 0);
    clock += 4.0;
    auto st = db->append_attempt(a);
    if (!st) return st.error().to_string();
  }
  auto st = db->set_status(status, schema::utc_now_iso8601());
  if (!st) return st.error().to_string();
  return "";
}

std::vector<std::string> paper_walker_ids() {
  std::vector<std::string> ids;
  for (int i = 1; i <= 14; ++i) ids.push_back("M" + std::to_string(i));
  for (int i = 1; i <= 7; ++i) ids.push_back("F" + std::to_string(i));
  return ids;
}

std::string paper_walkers_json() {
  std::string s = "[";
  const auto ids = paper_walker_ids();
  for (size_t i = 0; i < ids.size(); ++i)
    s += std::string(i ? "," : "") + "{\"id\":\"" + ids[i] + "\",\"label\":\"" + (i < 14 ? "male" : "female") + "\"}";
  return s + "]";
}

}  // namespace plm::analysis::testing
