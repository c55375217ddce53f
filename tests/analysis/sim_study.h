#pragma once
// Simulated studies for the analysis tests and benchmark: choices drawn from a
// planted distance matrix, and real session databases written through the
// schema layer.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "analysis/choice.h"
#include "schema/session_db.h"

namespace plm::analysis::testing {

// Points on a plane for `n` walkers in two groups (the first `group_a` walkers
// around one centre, the rest around another), and their Euclidean distances
// scaled into (0, 1).
Eigen::MatrixXd planted_two_groups(int n, int group_a, std::uint64_t seed);

// Each trial shows 4 distinct random walkers; the participant picks the pair
// with the smallest planted distance plus Gaussian noise of sd `noise`
// (random_choice: a uniformly random pair, ignoring the distances).
std::vector<Choice> simulate_choices(const Eigen::MatrixXd& planted, int participants, int trials,
                                     double noise, std::uint64_t seed, bool random_choice = false);

// Walker ids W0..W{n-1} with labels "a" for the first group_a and "b" for the rest.
std::string walkers_json(int n, int group_a);

// A session row with sensible defaults.
schema::SessionInfo session_info(const std::string& participant, int n_walkers, int group_a,
                                 const std::string& hash = "hash-default");

// Writes a session database at `path` through SessionDb::create and
// append_attempt: its answered trials are `choices` (participant ignored),
// every `timeout_every`-th trial (0 = never) is preceded by a timed-out attempt.
// Status is set to `status`. Returns "" or an error line.
std::string write_session(const std::string& path, const schema::SessionInfo& info,
                          const std::vector<Choice>& choices, int timeout_every,
                          schema::SessionStatus status = schema::SessionStatus::completed,
                          const std::vector<std::string>& ids = {});

// The paper's walkers: M1..M14 labelled "male", then F1..F7 labelled "female".
std::vector<std::string> paper_walker_ids();
std::string paper_walkers_json();

// One answered trial of participant 0: the four walkers shown and the two chosen.
inline Choice trial(std::array<int, 4> shown, int a, int b) { return Choice{0, shown, a, b}; }

}  // namespace plm::analysis::testing
