#include "analysis/inclusion.h"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>

#include "analysis/reliability.h"

namespace plm::analysis {
namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& x : v) out += (out.empty() ? "" : ", ") + x;
  return out;
}

}  // namespace

Result<Selection> select_trials(const Study& study, const InclusionOptions& opt) {
  Selection sel;
  std::map<std::string, size_t> stats_of;  // participant -> index in sel.stats
  std::vector<int> candidates;
  int incomplete = 0;
  // Step 1: status and explicit exclusions.
  for (int s = 0; s < static_cast<int>(study.sessions.size()); ++s) {
    const SessionEntry& e = study.sessions[s];
    const std::string& p = e.info.participant;
    if (e.info.status != schema::SessionStatus::completed && !opt.include_incomplete) {
      ++incomplete;
      sel.exclusions.push_back({e.info.uuid, p, e.file,
                                std::string("session ") + schema::to_string(e.info.status) +
                                    " (not completed; --include-incomplete counts it)"});
      continue;
    }
    if (e.info.responders.size() > 1 && !opt.include_mixed) {
      sel.exclusions.push_back({e.info.uuid, p, e.file, "answered by more than one responder (" +
                                                            join(e.info.responders) +
                                                            "; --include-mixed counts it)"});
      continue;
    }
    // A pilot or CI session among a lab's files must not count as a participant.
    const bool simulated = std::find(e.info.responders.begin(), e.info.responders.end(), "simulated") !=
                           e.info.responders.end();
    if (simulated && e.info.responders.size() == 1 && !opt.include_simulated) {
      sel.exclusions.push_back({e.info.uuid, p, e.file,
                                "answered by a simulated observer (--include-simulated counts it)"});
      continue;
    }
    if (std::find(opt.exclude.begin(), opt.exclude.end(), p) != opt.exclude.end()) {
      sel.exclusions.push_back({e.info.uuid, p, e.file, "participant excluded by --exclude"});
      continue;
    }
    int answered = 0;
    for (const AttemptRow& a : e.attempts) answered += !a.practice && a.outcome == schema::Outcome::answered;
    if (answered == 0)
      return InputError{e.file, "session " + e.info.uuid, "no answered trials (participant " + p +
                                                             "; leave it out with --exclude " + p + ")"};
    candidates.push_back(s);
  }
  // Step 2: per-participant statistics over their counted sessions.
  std::map<std::string, std::vector<double>> rts;
  for (int s : candidates) {
    const SessionEntry& e = study.sessions[s];
    auto [it, fresh] = stats_of.emplace(e.info.participant, sel.stats.size());
    if (fresh) {
      sel.stats.emplace_back();
      sel.stats.back().participant = e.info.participant;
    }
    ParticipantStats& st = sel.stats[it->second];
    st.sessions.push_back(e.info.uuid);
    for (const AttemptRow& a : e.attempts) {
      if (a.practice) continue;
      st.dropped_frames += a.frames_dropped;
      if (a.outcome == schema::Outcome::answered) {
        ++st.answered;
        if (a.second_click_s >= 0) rts[st.participant].push_back(a.second_click_s);
      } else if (a.outcome == schema::Outcome::timeout) {
        ++st.timeouts;
      } else {
        ++st.aborted;
      }
    }
  }
  for (ParticipantStats& st : sel.stats) {
    st.median_rt_s = percentile(rts[st.participant], 0.5);
    st.timeout_share = st.answered + st.timeouts ? double(st.timeouts) / (st.answered + st.timeouts) : 0.0;
    // Step 3: exclusion by criteria, with the measured value in the reason.
    if (opt.max_median_rt_s && st.median_rt_s > *opt.max_median_rt_s)
      st.excluded = "median RT " + fmt(st.median_rt_s) + " s > --max-median-rt " + fmt(*opt.max_median_rt_s);
    else if (opt.max_timeout_share && st.timeout_share > *opt.max_timeout_share)
      st.excluded = "timeout share " + fmt(st.timeout_share) + " > --max-timeout-share " + fmt(*opt.max_timeout_share);
  }
  // Step 4: the included sessions' answered trials as choices.
  std::map<std::string, int> pindex;
  for (int s : candidates) {
    const SessionEntry& e = study.sessions[s];
    const ParticipantStats& st = sel.stats[stats_of[e.info.participant]];
    if (!st.excluded.empty()) {
      sel.exclusions.push_back({e.info.uuid, st.participant, e.file, st.excluded});
      continue;
    }
    auto [it, fresh] = pindex.emplace(st.participant, static_cast<int>(sel.participants.size()));
    if (fresh) sel.participants.push_back(st.participant);
    sel.sessions.push_back(s);
    for (const AttemptRow& a : e.attempts) {
      if (a.practice || a.outcome != schema::Outcome::answered) continue;
      Choice c;
      c.participant = it->second;
      for (int k = 0; k < 4; ++k) c.shown[k] = a.walkers[k];
      c.chosen_a = a.chosen_1;
      c.chosen_b = a.chosen_2;
      sel.choices.push_back(c);
      if (a.second_click_s >= 0) sel.rts_s.push_back(a.second_click_s);
    }
  }
  if (sel.choices.empty()) {
    const std::string file = study.files.empty() ? std::string() : study.files.front();
    if (incomplete > 0 && candidates.empty())
      return InputError{file, "", "no completed sessions to analyse (" + std::to_string(incomplete) +
                                      " incomplete; --include-incomplete counts them)"};
    return InputError{file, "", "no sessions left to analyse after exclusions"};
  }
  return sel;
}

}  // namespace plm::analysis
