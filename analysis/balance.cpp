#include "analysis/balance.h"

#include <algorithm>
#include <set>

namespace plm::analysis {

StudyBalance study_balance(const Study& study, const Selection& sel) {
  StudyBalance b;
  const size_t n = study.walkers.size();
  b.position_counts.assign(n, {0, 0, 0, 0});
  b.appearances.assign(n, 0);
  std::vector<int> pairs(n * n, 0);
  for (const Choice& c : sel.choices) {
    ++b.trials;
    for (int k = 0; k < 4; ++k) {
      const size_t w = size_t(c.shown[size_t(k)]);
      ++b.position_counts[w][size_t(k)];
      ++b.appearances[w];
      for (int j = k + 1; j < 4; ++j) {
        const size_t v = size_t(c.shown[size_t(j)]);
        ++pairs[std::min(w, v) * n + std::max(w, v)];
      }
    }
  }
  if (n > 0) {
    b.cell_min = b.cell_max = b.position_counts[0][0];
    b.appearance_min = b.appearance_max = b.appearances[0];
  }
  for (size_t w = 0; w < n; ++w) {
    const auto [lo, hi] = std::minmax_element(b.position_counts[w].begin(), b.position_counts[w].end());
    if (b.worst_walker < 0 || *hi - *lo > b.position_spread) b.position_spread = *hi - *lo, b.worst_walker = int(w);
    b.cell_min = std::min(b.cell_min, *lo);
    b.cell_max = std::max(b.cell_max, *hi);
    b.appearance_min = std::min(b.appearance_min, b.appearances[w]);
    b.appearance_max = std::max(b.appearance_max, b.appearances[w]);
  }
  bool first = true;
  for (size_t a = 0; a < n; ++a)
    for (size_t c = a + 1; c < n; ++c) {
      const int v = pairs[a * n + c];
      b.pair_min = first ? v : std::min(b.pair_min, v);
      b.pair_max = first ? v : std::max(b.pair_max, v);
      first = false;
    }
  if (b.trials == 0 || b.position_spread == 0) b.worst_walker = -1;

  std::set<std::string> schemes;
  for (int s : sel.sessions) {
    const schema::SessionInfo& i = study.sessions[size_t(s)].info;
    ++b.sessions;
    if (!i.participant_index) continue;
    ++b.counterbalanced;
    b.participant_indices.push_back(*i.participant_index);
    if (!i.counterbalancing.empty()) schemes.insert(i.counterbalancing);
  }
  b.schemes.assign(schemes.begin(), schemes.end());
  std::sort(b.participant_indices.begin(), b.participant_indices.end());
  for (size_t k = 1; k < b.participant_indices.size(); ++k)
    if (b.participant_indices[k] == b.participant_indices[k - 1] &&
        (b.repeated_indices.empty() || b.repeated_indices.back() != b.participant_indices[k]))
      b.repeated_indices.push_back(b.participant_indices[k]);
  const std::set<int> present(b.participant_indices.begin(), b.participant_indices.end());
  if (!present.empty())
    for (int g = 0; g <= *present.rbegin() / 4; ++g) {
      bool all = true;
      for (int r = 0; r < 4; ++r) all = all && present.count(4 * g + r);
      b.complete_groups += all;
    }
  return b;
}

nlohmann::json to_json(const StudyBalance& b, const std::vector<std::string>& ids) {
  nlohmann::json pos = nlohmann::json::object(), app = nlohmann::json::object();
  for (size_t w = 0; w < ids.size() && w < b.position_counts.size(); ++w) {
    pos[ids[w]] = b.position_counts[w];
    app[ids[w]] = b.appearances[w];
  }
  return {{"trials", b.trials},
          {"positions", {"top_left", "top_right", "bottom_left", "bottom_right"}},
          {"position_counts", pos},
          {"position_spread", b.position_spread},
          {"worst_walker", b.worst_walker >= 0 ? nlohmann::json(ids[size_t(b.worst_walker)]) : nlohmann::json(nullptr)},
          {"cell_min", b.cell_min},
          {"cell_max", b.cell_max},
          {"cell_spread", b.cell_max - b.cell_min},
          {"appearances", app},
          {"appearance_spread", b.appearance_max - b.appearance_min},
          {"pair_min", b.pair_min},
          {"pair_max", b.pair_max},
          {"pair_spread", b.pair_max - b.pair_min},
          {"counterbalancing",
           {{"sessions", b.sessions},
            {"counterbalanced", b.counterbalanced},
            {"schemes", b.schemes},
            {"participant_indices", b.participant_indices},
            {"repeated_indices", b.repeated_indices},
            {"complete_groups", b.complete_groups}}}};
}

std::string balance_sentence(const StudyBalance& b) {
  std::string s = "walker x screen position over " + std::to_string(b.trials) + " trials: spread " +
                  std::to_string(b.position_spread) +
                  " (the most a walker's four position counts differ; 0 = every walker at every position equally "
                  "often), cells " + std::to_string(b.cell_min) + " to " + std::to_string(b.cell_max) +
                  "; walkers shown " + std::to_string(b.appearance_min) + " to " + std::to_string(b.appearance_max) +
                  " times; pairs shown together " + std::to_string(b.pair_min) + " to " + std::to_string(b.pair_max) +
                  " times (spread " + std::to_string(b.pair_max - b.pair_min) + ")";
  if (b.counterbalanced > 0) {
    std::string schemes;
    for (const auto& x : b.schemes) schemes += (schemes.empty() ? "" : ", ") + x;
    s += "; " + std::to_string(b.counterbalanced) + " of " + std::to_string(b.sessions) +
         " sessions counterbalanced (" + schemes + ", " + std::to_string(b.complete_groups) + " complete groups of 4";
    if (!b.repeated_indices.empty()) s += ", " + std::to_string(b.repeated_indices.size()) + " indices repeated";
    s += ")";
  } else {
    s += "; no session counterbalanced";
  }
  return s;
}

}  // namespace plm::analysis
