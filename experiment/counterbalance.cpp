#include "experiment/counterbalance.h"

#include <algorithm>
#include <cstdint>

#include "experiment/study_config.h"
#include "experiment/trial_plan.h"
#include "stimuli/input_file.h"
#include "stimuli/random.h"

namespace plm::experiment {
namespace {

constexpr std::uint64_t kMask63 = (std::uint64_t(1) << 63) - 1;
// The start phases of a counterbalanced participant's real screens (the plan
// uses streams 1 to 3 of a seed).
constexpr std::uint64_t kPhaseStream = 4;

// A bijection of [0, 2^63): xor-shifts and multiplications by odd constants
// modulo 2^63 (each one-to-one), in the manner of SplitMix64's finaliser.
std::uint64_t mix63(std::uint64_t x) {
  x &= kMask63;
  x ^= x >> 31;
  x = (x * 0x7fb5d329728ea185ULL) & kMask63;
  x ^= x >> 27;
  x = (x * 0x81dadef4bc2dd44dULL) & kMask63;
  x ^= x >> 33;
  return x;
}

}  // namespace

void read_counterbalancing(JsonObjectReader& config, const std::string& key, StudyCounterbalancing& out) {
  config.object(key, [&](JsonObjectReader& t) {
    t.string("scheme", out.scheme);
    if (!t.failed() && out.scheme != "none" && out.scheme != "latin_square")
      return t.fail("scheme", "expected \"none\" or \"latin_square\"");
    t.strings("participants", out.participants);
    for (size_t i = 0; i < out.participants.size() && !t.failed(); ++i) {
      const std::string at = "participants[" + std::to_string(i) + "]";
      if (out.participants[i].empty()) return t.fail(at, "expected a non-empty participant id");
      for (size_t k = 0; k < i; ++k)
        if (out.participants[k] == out.participants[i])
          return t.fail(at, "participant " + printable(out.participants[i].substr(0, 80)) + " is listed twice (also at [" +
                                std::to_string(k) + "])");
    }
    t.integer("participant_count", out.participant_count, 0, 1000000);
    if (t.failed()) return;
    if (!out.participants.empty() && out.participant_count != 0 &&
        out.participant_count != int(out.participants.size()))
      return t.fail("participant_count", "is " + std::to_string(out.participant_count) + " but participants lists " +
                                             std::to_string(out.participants.size()) + "; give one of them");
    if (out.scheme == "latin_square" && out.size() == 0)
      return t.fail("scheme", "latin_square needs the study's participants: a participants list or a "
                              "participant_count above 0");
  });
}

nlohmann::json to_json(const StudyCounterbalancing& c) {
  return {{"scheme", c.scheme}, {"participants", c.participants}, {"participant_count", c.participant_count}};
}

long long derive_seed(long long study_seed, SeedDomain domain, long long k) {
  const std::uint64_t base =
      mix63(static_cast<std::uint64_t>(study_seed) + 0x9e3779b97f4a7c15ULL * static_cast<unsigned>(domain));
  return static_cast<long long>(mix63(base + static_cast<std::uint64_t>(k)));
}

Result<std::optional<Counterbalance>> assign_counterbalance(const StudyConfig& c, const std::string& config_file,
                                                           const std::string& participant, std::optional<int> index,
                                                           std::optional<long long> seed) {
  const StudyCounterbalancing& cb = c.counterbalancing;
  if (cb.scheme == "none") {
    if (index)
      return InputError{"--participant-index", "",
                        std::string("the study configuration does not counterbalance (counterbalancing.scheme is "
                                    "\"none\"") + (config_file.empty() ? "; no --config given)" : " in " + config_file + ")")};
    return std::optional<Counterbalance>{};
  }
  const std::string cfg = config_file.empty() ? "study configuration" : config_file;
  const int n = cb.size();
  Counterbalance a;
  a.scheme = cb.scheme;
  a.participants = n;
  const std::string range = " (0 to " + std::to_string(n - 1) + ")";
  if (index) {
    if (*index < 0 || *index >= n)
      return InputError{"--participant-index", "", std::to_string(*index) + " is out of range: the study names " +
                                                       std::to_string(n) + " participants" + range};
    a.participant_index = *index;
    a.participant = participant;
    if (!cb.participants.empty()) {
      const std::string& listed = cb.participants[size_t(*index)];
      if (!participant.empty() && participant != listed)
        return InputError{cfg, "key counterbalancing.participants[" + std::to_string(*index) + "]",
                          "is " + printable(listed) + ", not --participant " + printable(participant) +
                              " (without --participant-index the participant is looked up in the list)"};
      a.participant = listed;
    }
  } else {
    if (cb.participants.empty())
      return InputError{"--participant-index", "",
                        "required: the study counterbalances over counterbalancing.participant_count = " +
                            std::to_string(n) + " participants in " + cfg + "; pass this participant's index" + range};
    if (participant.empty())
      return InputError{"plm-experiment", "", "--participant ID (or --participant-index K) is required (see --help)"};
    auto it = std::find(cb.participants.begin(), cb.participants.end(), participant);
    if (it == cb.participants.end())
      return InputError{cfg, "key counterbalancing.participants",
                        "does not list participant " + printable(participant) + " (" + std::to_string(n) +
                            " listed); add them to the list, or pass --participant-index K"};
    a.participant_index = int(it - cb.participants.begin());
    a.participant = participant;
  }
  const std::optional<long long> study_seed = seed ? seed : c.seed;
  if (!study_seed)
    return InputError{cfg, "key seed",
                      "counterbalancing (" + cb.scheme + ") needs the study's seed, from which every participant's "
                      "plan derives: set seed to a whole number (the same for every session of the study)"};
  a.study_seed = *study_seed;
  a.group = a.participant_index / 4;
  a.rotation = a.participant_index % 4;
  a.session_seed = derive_seed(a.study_seed, SeedDomain::participant, a.participant_index);
  a.plan_seed = derive_seed(a.study_seed, SeedDomain::group, a.group);
  return std::optional<Counterbalance>(a);
}

Result<std::vector<schema::PlannedScreen>> make_counterbalanced_plan(const StudyConfig& c,
                                                                    const std::vector<std::string>& walker_ids,
                                                                    const Counterbalance& a) {
  // The group's screens.
  PlanRequest g;
  g.walker_ids = walker_ids;
  g.design = c.design;
  g.seed = a.plan_seed;
  g.slots = default_slot_count(c);
  g.balance_block = c.trials;
  auto real = make_plan(g);
  if (!real) return real.error();
  if (c.design == "balanced") {
    // The real screens: this group's block of the study's balanced chain.
    PlanRequest chain = g;
    chain.seed = derive_seed(a.study_seed, SeedDomain::chain, 0);
    chain.slots = (a.group + 1) * c.trials;
    auto blocks = make_plan(chain);
    if (!blocks) return blocks.error();
    for (int s = 0; s < c.trials && s < int(real->size()); ++s)
      (*real)[size_t(s)].walkers = (*blocks)[size_t(a.group * c.trials + s)].walkers;
  }
  // The Latin-square row, and the participant's own start phases.
  Random phases(a.session_seed, kPhaseStream);
  for (schema::PlannedScreen& p : *real) {
    const std::array<std::string, 4> w = p.walkers;
    for (int k = 0; k < 4; ++k) p.walkers[size_t((k + a.rotation) % 4)] = w[size_t(k)];
    for (double& ph : p.phases) ph = phases.unit();
  }
  // Practice screens: the participant's own (random, as in every plan).
  PlanRequest pr;
  pr.walker_ids = walker_ids;
  pr.seed = a.session_seed;
  pr.practice_slots = default_practice_slot_count(c);
  pr.slots = 0;
  auto plan = make_plan(pr);
  if (!plan) return plan.error();
  plan->insert(plan->end(), real->begin(), real->end());
  return plan;
}

void record_counterbalance(const Counterbalance& a, schema::SessionInfo& info) {
  info.participant_index = a.participant_index;
  info.counterbalancing = a.scheme;
  info.study_seed = a.study_seed;
  info.plan_seed = a.plan_seed;
  info.position_rotation = a.rotation;
}

void copy_counterbalance(const schema::SessionInfo& from, schema::SessionInfo& to) {
  to.participant_index = from.participant_index;
  to.counterbalancing = from.counterbalancing;
  to.study_seed = from.study_seed;
  to.plan_seed = from.plan_seed;
  to.position_rotation = from.position_rotation;
}

}  // namespace plm::experiment
