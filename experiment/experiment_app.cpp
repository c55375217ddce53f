#include "experiment/experiment_app.h"

#include <csignal>
#include <filesystem>
#include <map>
#include <ostream>
#include <random>

#include "experiment/counterbalance.h"
#include "experiment/demographics.h"
#include "experiment/headless_runner.h"
#include "experiment/screen_text.h"
#include "experiment/session_csv.h"
#include "experiment/session_lock.h"
#include "experiment/session_log.h"
#include "experiment/system_check.h"
#include "experiment/trial_plan.h"
#include "plm/version.h"
#include "stimuli/builtin/builtin_summary.h"
#include "stimuli/procedural_walker.h"

namespace plm::experiment {
namespace fs = std::filesystem;
namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) { g_stop.store(true); }

// One line on stderr, exit 2.
int bad(std::ostream& err, const InputError& e) {
  err << e.to_string() << "\n";
  return 2;
}

int count_outcome(const std::vector<schema::AttemptRecord>& a, schema::Outcome o, bool practice = false) {
  int n = 0;
  for (const auto& x : a) n += x.outcome == o && x.practice == practice;
  return n;
}

// A random seed for sessions without one (recorded, so the plan can be redrawn).
long long random_seed() {
  std::random_device rd;
  unsigned long long s = (static_cast<unsigned long long>(rd()) << 31) ^ rd();
  return static_cast<long long>(s & 0x7fffffffffffULL);
}

// Moves FILE (and its -wal/-shm companions) to FILE.bak-<timestamp>; never deletes.
Result<std::string> move_aside(const std::string& path) {
  std::string stamp = schema::utc_now_iso8601();
  for (char& c : stamp)
    if (c == ':' || c == '.') c = '-';
  std::string target = path + ".bak-" + stamp;
  std::error_code ec;
  if (fs::exists(target, ec)) return InputError{path, "", "cannot move aside: " + target + " exists"};
  fs::rename(path, target, ec);
  if (ec) return InputError{path, "", "cannot move aside to " + target + ": " + ec.message()};
  for (const char* suffix : {"-wal", "-shm"}) {
    if (fs::exists(path + suffix, ec)) fs::rename(path + suffix, target + suffix, ec);
  }
  return target;
}

// Who answers in this run, as recorded per attempt (attempt.responder).
std::string responder_of(bool replay, bool simulated) {
  return replay ? "replay" : simulated ? "simulated" : "person";
}

std::string describe_responder(const std::string& r) {
  return r == "person" ? "a person" : r == "replay" ? "a replay (--replay)" : "a simulated observer (--simulate)";
}

// "" when `responder` is who answered the session so far; else why resuming
// with it would mix responders. Without recorded attempts, the session's mode says.
std::string responder_mix(const schema::SessionInfo& i, const std::string& responder) {
  std::vector<std::string> before = i.responders;
  if (before.empty())
    before.push_back(i.mode == "replay" ? "replay" : !i.observer_json.empty() ? "simulated" : "person");
  for (const auto& b : before)
    if (b != responder)
      return "was answered by " + describe_responder(b) + "; resuming it with " + describe_responder(responder) +
             " would mix their answers in one session";
  return "";
}

bool has_started(const std::vector<schema::EventRecord>& events) {
  for (const auto& e : events)
    if (e.kind == "start" || e.kind == "resume_session") return true;
  return false;
}

// True when a start (or resume_session) event came after the first `before` events.
bool started_since(const schema::SessionDb& db, size_t before) {
  auto ev = db.events();
  if (!ev) return true;
  return has_started(std::vector<schema::EventRecord>(ev->begin() + long(std::min(before, ev->size())), ev->end()));
}

size_t event_count(const schema::SessionDb& db) {
  auto ev = db.events();
  return ev ? ev->size() : 0;
}

// A session that never showed its first screen: no attempt and no start event.
Result<bool> never_started_session(const std::string& path) {
  auto d = schema::SessionDb::open_read_only(path);
  if (!d) return d.error();
  auto att = d->attempts();
  if (!att) return att.error();
  auto ev = d->events();
  if (!ev) return ev.error();
  return att->empty() && !has_started(*ev);
}

// Removes a database this run created (and its -wal/-shm); nothing was recorded in it.
void remove_database(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path + suffix, ec);
}

// True when the session cannot go on: no unused plan screen of the kind it needs next.
bool plan_used_up(const std::vector<schema::PlannedScreen>& plan, const ResumePoint& r, const StudyConfig& c) {
  int practice = 0, real = 0;
  for (const auto& p : plan) (p.practice ? practice : real) += 1;
  if (r.practice_answered < c.practice_trials) return r.next_practice_slot >= practice;
  return r.answered < c.trials && r.next_slot >= real;
}

// The end of a session: its final status recorded, the summary line and a
// hint that agree with what the file says.
struct SessionEnd {
  schema::SessionDb& db;
  TrialScheduler& scheduler;
  const StudyConfig& config;
  const std::vector<schema::PlannedScreen>& plan;
  const std::string& path;
  std::ostream& out;
  std::ostream& err;

  // Records the status and prints the summary; `rc` 1 after an I/O failure.
  // Returns the exit code: rc, else 3 unless completed.
  int finish(int rc) {
    const auto recorded = summarise(rc);
    if (!recorded) return rc ? rc : 1;
    if (*recorded == schema::SessionStatus::running)
      out << "the database still says running: once the cause is fixed (e.g. disk space freed), --resume marks "
             "it crashed and continues it\n";
    else if (*recorded != schema::SessionStatus::completed && used_up())
      out << "the plan is used up (every planned screen was shown): this session cannot be continued; start a "
             "new session with a new --db\n";
    else if (*recorded != schema::SessionStatus::completed)
      out << "the session can be continued with --resume\n";
    out.flush();
    if (rc != 0) return rc;
    return *recorded == schema::SessionStatus::completed ? 0 : 3;
  }

  int compare_replay(const std::vector<schema::AttemptRecord>& recorded, const std::string& replay_path,
                     bool headless) {
    int rc = 0;
    if (!summarise(rc) || rc != 0) return 1;
    std::vector<schema::AttemptRecord> replayed = *db.attempts();
    // A recording that stopped without ending (a crash) makes the replay stop
    // on the next screen, which it logs as an aborted attempt of its own.
    if (replayed.size() == recorded.size() + 1 && replayed.back().outcome == schema::Outcome::aborted)
      replayed.pop_back();
    // Headless, times are exact; in a window, clicks land on the real clock
    // a little after their due time.
    std::string diff = compare_attempts(recorded, replayed, headless ? 1e-9 : kWindowReplayToleranceS);
    if (!diff.empty()) {
      err << "plm-experiment: " << path << ": replay differs from " << replay_path << ": " << diff << "\n";
      return 1;
    }
    out << "replay matches " << replay_path << ": " << replayed.size() << " attempts identical\n";
    return 0;
  }

 private:
  bool used_up() const {
    auto att = db.attempts();
    return att && plan_used_up(plan, resume_point(*att), config);
  }

  // The status as the file now holds it (running when the end could not be written).
  std::optional<schema::SessionStatus> summarise(int& rc) {
    const schema::SessionStatus status = scheduler.final_status();
    if (auto s = db.set_status(status, schema::utc_now_iso8601()); !s) {
      if (rc == 0) err << "plm-experiment: " << s.error().to_string() << "\n";
      rc = 1;
    }
    auto now = db.session();
    const schema::SessionStatus recorded = now ? now->status : schema::SessionStatus::running;
    auto att = db.attempts();
    if (!att) {
      err << "plm-experiment: " << att.error().to_string() << "\n";
      return std::nullopt;
    }
    const std::string state = recorded == status ? std::string(schema::to_string(recorded))
                                                 : "stopped by a write error (the database still says running)";
    out << "session " << db.session_uuid() << " " << state << ": " << count_outcome(*att, schema::Outcome::answered)
        << " of " << config.trials << " trials answered, " << count_outcome(*att, schema::Outcome::timeout)
        << " timeouts, " << count_outcome(*att, schema::Outcome::aborted) << " aborted attempts -> " << path << "\n";
    return recorded;
  }
};

}  // namespace

std::atomic<bool>& stop_flag() { return g_stop; }

void install_signal_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // A write to a lost X server (or a closed pipe) must be an error, not a kill.
  std::signal(SIGPIPE, SIG_IGN);
}

std::string compare_attempts(const std::vector<schema::AttemptRecord>& a, const std::vector<schema::AttemptRecord>& b,
                             double time_tolerance_s) {
  if (a.size() != b.size())
    return std::to_string(a.size()) + " recorded attempts, " + std::to_string(b.size()) + " replayed";
  auto same_time = [&](const std::optional<double>& x, const std::optional<double>& y) {
    return x.has_value() == y.has_value() && (!x || std::abs(*x - *y) < time_tolerance_s);
  };
  for (size_t i = 0; i < a.size(); ++i) {
    const auto &x = a[i], &y = b[i];
    std::string where = std::string(x.practice ? "practice " : "") + "trial " + std::to_string(x.trial) +
                        " attempt " + std::to_string(x.attempt) + ": ";
    if (x.practice != y.practice || x.trial != y.trial || x.attempt != y.attempt || x.slot != y.slot)
      return where + "different trial order";
    if (x.walkers != y.walkers || x.phases != y.phases) return where + "different screen";
    if (x.outcome != y.outcome) return where + "different outcome";
    if (x.chosen_1 != y.chosen_1 || x.chosen_2 != y.chosen_2) return where + "different choice";
    if (!same_time(x.first_click_s, y.first_click_s) || !same_time(x.second_click_s, y.second_click_s))
      return where + "different click times";
    if (x.outcome == schema::Outcome::answered && x.input_method != y.input_method)
      return where + "different input method";
  }
  return "";
}

namespace {

// ---- tool actions ----

int write_default_config(const ExperimentOptions& o, std::ostream& out, std::ostream& err) {
  StudyConfig c;
  if (auto s = write_study_config(c, o.write_config, o.force); !s) {
    InputError e = s.error();
    if (e.message == "file already exists") e.message += " (use --force to replace it)";
    return bad(err, e);
  }
  out << "wrote the default study configuration to " << o.write_config << "\n";
  return 0;
}

// The window the options ask for; creates the screenshot folder.
Result<WindowRequest> window_request(const ExperimentOptions& o, const StudyConfig& config) {
  WindowRequest wr;
  wr.fullscreen = o.fullscreen;
  wr.monitor = o.monitor;
  wr.width = config.window_width;
  wr.height = config.window_height;
  wr.screenshot_dir = o.screenshot_dir;
  if (!o.screenshot_dir.empty()) {
    std::error_code ec;
    fs::create_directories(o.screenshot_dir, ec);
    if (ec) return InputError{o.screenshot_dir, "", "cannot create the screenshot folder: " + ec.message()};
  }
  return wr;
}

// --preview and --benchmark-frames: a window without a session.
int run_window_tool(const ExperimentOptions& o, const WindowHooks& window, const WindowRequest& wr,
                    const StudyConfig& config, std::ostream& err) {
  std::string set_name = o.preview.empty() ? o.stimuli : o.preview.front();
  auto set = open_stimulus_set(set_name);
  if (!set) return bad(err, set.error());
  if (!window.run_preview) {
    err << "plm-experiment: this build has no window front end (built without PLM_BUILD_GUI)\n";
    return 2;
  }
  Status s = Ok{};
  if (o.benchmark_frames > 0) {
    s = window.run_frame_benchmark(wr, *set, config, o.benchmark_frames);
  } else {
    std::vector<std::string> ids(o.preview.begin() + 1, o.preview.end());
    for (const auto& id : ids)
      if (!set->find(id)) return bad(err, InputError{set_name, "walker " + id, "no such walker in the set"});
    s = window.run_preview(wr, *set, config, ids, o.preview_frames);
  }
  if (!s) return bad(err, s.error());
  return 0;
}

// --check: the pre-session check's table; 0 when every check passed, 1 otherwise.
int run_check_tool(const ExperimentOptions& o, const WindowHooks& window, const WindowRequest& wr,
                   const StudyConfig& config, std::ostream& out, std::ostream& err) {
  auto set = open_stimulus_set(o.stimuli);
  if (!set) return bad(err, set.error());
  std::function<Result<std::vector<CheckRow>>()> display;
  if (window.run_check) display = [&] { return window.run_check(wr, *set, config); };
  return run_check(o.db, config.check, display, out);
}

// ---- a session ----

// The configuration as the screens show it: "{participant}" in the texts
// replaced by the participant's id (the recorded configuration keeps the placeholder).
StudyConfig with_participant(StudyConfig c, const std::string& participant) {
  const std::map<std::string, std::string> v{{"participant", participant}};
  for (std::string* t : {&c.texts.instructions, &c.texts.fixation, &c.texts.pause, &c.texts.end, &c.texts.form,
                         &c.texts.practice, &c.texts.break_text})
    *t = replace_placeholders(*t, v);
  return c;
}

// A usage error of the session options, as one line; nullopt when they are usable.
std::optional<std::string> session_usage_error(const ExperimentOptions& o, const WindowHooks& window) {
  if (o.db.empty()) return "plm-experiment: --db FILE is required (see --help)";
  // The id is shown on screen ({participant}) and stored as text.
  if (first_invalid_utf8(o.participant) != std::string::npos)
    return "plm-experiment: --participant: not valid UTF-8";
  const bool replay = !o.replay_path.empty();
  if (o.headless && o.simulate_path.empty() && !replay)
    return "plm-experiment: --headless needs --simulate OBSERVER.json or --replay SESSION.sqlite (nobody to answer)";
  if (!o.headless && !window.run_session)
    return "plm-experiment: this build has no window front end (built without PLM_BUILD_GUI); use --headless "
           "(with --simulate OBSERVER.json or --replay SESSION.sqlite)";
  return std::nullopt;
}

// The session a replay re-runs: its record, and its configuration.
struct Recording {
  schema::SessionInfo info;
  std::vector<schema::PlannedScreen> plan;
  std::vector<schema::AttemptRecord> attempts;
  StudyConfig config;
};

Result<Recording> read_recording(const std::string& path, const StimulusSetSummary& set) {
  auto src = schema::SessionDb::open_read_only(path);
  if (!src) return src.error();
  auto info = src->session();
  if (!info) return info.error();
  auto plan = src->plan();
  if (!plan) return plan.error();
  auto att = src->attempts();
  if (!att) return att.error();
  if (info->stimulus_set_hash != set.hash)
    return InputError{path, "session",
                      "recorded on stimulus set " + info->stimulus_set_name + " (hash " +
                          info->stimulus_set_hash.substr(0, 12) + "), not " + set.name + " (hash " +
                          set.hash.substr(0, 12) + "); pass its set with --stimuli"};
  auto c = study_config_from_json(nlohmann::json::parse(info->config_json, nullptr, false), path + ":config");
  if (!c) return c.error();
  return Recording{*info, *plan, *att, *c};
}

// What a session runs on once its database is open (new or resumed).
struct PreparedSession {
  std::optional<schema::SessionDb> db;
  StudyConfig config;
  std::vector<schema::PlannedScreen> plan;
  ResumePoint resume;
  double start_s = 0;
  schema::SessionInfo info;  // as found (resumed) or as created
  bool created = false;      // this run made the file (removed again if the session cannot start)
  std::optional<SimulatedObserver> observer;  // built (its truth loaded) before any file is created
};

// The set a session runs on: its summary always, its frames only where
// something draws or measures them (the window, a metric-truth observer).
struct SessionStimuli {
  StimulusSetSummary summary;
  std::optional<StimulusSet> frames;
};

bool session_needs_frames(const ExperimentOptions& o, const std::optional<ObserverConfig>& observer) {
  return !o.headless || (observer && observer->truth_kind == TruthKind::metric);
}

// --stimuli as open_stimulus_set reads it; without frames the built-in set's
// summary is the one baked at build time (nothing is generated).
Result<SessionStimuli> open_session_stimuli(const std::string& path_or_builtin, bool frames) {
  if (!frames && names_builtin_set(path_or_builtin)) {
    auto summary = builtin_stimulus_set_summary(path_or_builtin);
    if (!summary) return summary.error();
    return SessionStimuli{std::move(*summary), std::nullopt};
  }
  auto set = open_stimulus_set(path_or_builtin);
  if (!set) return set.error();
  SessionStimuli s{summarize(*set), std::nullopt};
  s.frames = std::move(*set);
  return s;
}

std::optional<InputError> make_observer(const std::optional<ObserverConfig>& c, const SessionStimuli& set,
                                        long long session_seed, std::optional<SimulatedObserver>& observer) {
  if (!c) return std::nullopt;
  auto ob = SimulatedObserver::create(*c, set.summary, set.frames ? &*set.frames : nullptr, session_seed);
  if (!ob) return ob.error();
  observer.emplace(std::move(*ob));
  return std::nullopt;
}

// Whether --db still names a session to continue after --force or a session
// that never started moved it aside (with a line on `err` saying so).
Result<bool> database_in_the_way(const ExperimentOptions& o, std::ostream& err) {
  std::error_code ec;
  bool exists = fs::exists(o.db, ec) || fs::is_symlink(o.db, ec);
  if (exists && o.force && !o.resume) {
    auto moved = move_aside(o.db);
    if (!moved) return moved.error();
    err << "plm-experiment: moved the old " << o.db << " aside to " << *moved << "\n";
    exists = false;
  }
  if (exists && !o.resume) {
    // A session that never reached its first screen (killed while the window
    // opened) holds nothing of a participant: it does not block a new one.
    auto never = never_started_session(o.db);
    if (!never) return never.error();
    if (*never) {
      auto moved = move_aside(o.db);
      if (!moved) return moved.error();
      err << "plm-experiment: " << o.db << " held a session that never started; moved it aside to " << *moved << "\n";
      exists = false;
    }
  }
  return exists;
}

// Opens the existing session in --db to continue it, or refuses with why.
Status resume_session(const ExperimentOptions& o, const SessionStimuli& set, const std::string& responder,
                      const std::optional<ObserverConfig>& observer_config, PreparedSession& p, std::ostream& out,
                      std::ostream& err) {
  auto d = schema::SessionDb::open_for_append(o.db);
  if (!d) return d.error();
  auto si = d->session();
  if (!si) return si.error();
  schema::SessionInfo& info = p.info;
  info = *si;
  auto att = d->attempts();
  if (!att) return att.error();
  auto ev = d->events();
  if (!ev) return ev.error();
  if (info.status == schema::SessionStatus::running) {
    // We hold the lock, so nobody runs it now: the previous run died without ending it.
    double t = recorded_clock_end(*att, *ev);
    d->append_event({t, schema::utc_now_iso8601(), "crashed", "found running at start; marked crashed"});
    d->set_status(schema::SessionStatus::crashed, "");
    info.status = schema::SessionStatus::crashed;
    err << "plm-experiment: " << o.db << ": session " << info.uuid << " was left running; marked crashed\n";
  }
  auto c = study_config_from_json(nlohmann::json::parse(info.config_json, nullptr, false), o.db + ":config");
  if (!c) return c.error();
  auto plan = d->plan();
  if (!plan) return plan.error();
  p.resume = resume_point(*att);
  const bool used_up = info.status != schema::SessionStatus::completed && plan_used_up(*plan, p.resume, *c);
  if (!o.resume) {
    std::string what = info.status == schema::SessionStatus::completed
                           ? "holds a completed session; use a new --db, or --force to move it aside"
                       : used_up ? "holds a session that ended when its plan ran out (every planned screen was "
                                   "shown); it cannot be continued: use a new --db, or --force to move it aside"
                                 : std::string("holds an unfinished session (") + schema::to_string(info.status) +
                                       "); use --resume to continue it or --force to move it aside";
    return InputError{o.db, "", what};
  }
  if (info.status == schema::SessionStatus::completed)
    return InputError{o.db, "", "the session is already completed; nothing to resume"};
  if (used_up)
    return InputError{o.db, "", "the session's plan is used up (every planned screen was shown); it "
                                "cannot be continued: start a new session with a new --db"};
  if (!o.participant.empty() && o.participant != info.participant)
    return InputError{o.db, "session", "belongs to participant " + info.participant + ", not " + o.participant};
  if (info.stimulus_set_hash != set.summary.hash)
    return InputError{o.db, "session", "was recorded on stimulus set " + info.stimulus_set_name +
                                           " with another hash; pass the same set with --stimuli"};
  if (auto mix = responder_mix(info, responder); !mix.empty() && !o.mix_responders)
    return InputError{o.db, "session", mix + " (add --mix-responders to do so on purpose; plm-analyze "
                                             "then leaves the session out unless --include-mixed)"};
  p.config = *c;  // the session continues under its own configuration
  p.plan = *plan;
  p.start_s = recorded_clock_end(*att, *ev) + 1.0;
  if (auto e = make_observer(observer_config, set, info.seed, p.observer)) return *e;
  if (auto mix = responder_mix(info, responder); !mix.empty())
    d->append_event({p.start_s, schema::utc_now_iso8601(), "mixed_responders", "resumed by " + responder + " (--mix-responders)"});
  if (auto s = d->set_status(schema::SessionStatus::running, ""); !s) return s.error();
  p.db.emplace(std::move(*d));
  out << "resuming session " << info.uuid << " of " << info.participant << ": " << p.resume.answered << " of "
      << p.config.trials << " trials answered\n";
  return Ok{};
}

// What a new session records about its participant beyond the id: the
// demographic answers and the place in a counterbalanced study.
struct ParticipantSetup {
  std::string demographics_json;                // "" = none given (the window form may fill it in)
  std::optional<Counterbalance> counterbalance;  // unset: the study does not counterbalance
};

// Checked before any file is touched. Answers: --demographics FILE.json, else
// the observer file's demographics key (a replay keeps the recorded ones).
Result<ParticipantSetup> participant_setup(const ExperimentOptions& o, const StudyConfig& config,
                                           const std::optional<ObserverConfig>& observer, const Recording* recording) {
  ParticipantSetup s;
  if (o.resume && !o.demographics_path.empty())
    return InputError{"--demographics", "", "only for a new session (a resumed session keeps the answers it recorded)"};
  if (o.resume) return s;  // a resumed session keeps what it recorded
  if (!o.demographics_path.empty()) {
    auto d = load_demographics(o.demographics_path, config.demographics);
    if (!d) return d.error();
    s.demographics_json = *d;
  } else if (recording) {
    s.demographics_json = recording->info.demographics_json;
  } else if (observer && !observer->demographics.is_null()) {
    auto d = validated_demographics(observer->demographics, config.demographics, o.simulate_path, "demographics.");
    if (!d) return d.error();
    s.demographics_json = *d;
  }
  if (!recording) {
    auto a = assign_counterbalance(config, o.config_path, o.participant, o.participant_index, o.seed);
    if (!a) return a.error();
    s.counterbalance = *a;
  }
  return s;
}

// Creates --db with a new session (a replay's on the recorded plan and seed).
Status create_session(const ExperimentOptions& o, const SessionStimuli& set, StudyConfig config,
                      const std::optional<ObserverConfig>& observer_config, const Recording* recording,
                      const ParticipantSetup& setup, PreparedSession& p) {
  if (o.resume) return InputError{o.db, "", "no such session database to resume"};
  const std::optional<Counterbalance>& cb = setup.counterbalance;
  const std::string participant = cb ? cb->participant : o.participant;
  if (participant.empty() && !recording) return InputError{"plm-experiment", "", "--participant ID is required (see --help)"};
  long long seed = cb ? cb->session_seed : o.seed ? *o.seed : config.seed ? *config.seed : random_seed();
  if (recording) seed = recording->info.seed;
  // Counterbalanced, the recorded configuration keeps the study's seed (the
  // session's own seed is derived from it and the participant's index).
  config.seed = cb ? cb->study_seed : seed;
  if (auto e = make_observer(observer_config, set, seed, p.observer)) return *e;
  if (recording) {
    p.plan = recording->plan;
  } else {
    auto plan = cb ? make_counterbalanced_plan(config, set.summary.ids(), *cb)
                   : make_study_plan(config, set.summary.ids(), seed);
    if (!plan) {
      InputError e = plan.error();
      e.file = o.stimuli;
      return e;
    }
    p.plan = *plan;
  }
  schema::SessionInfo& info = p.info;
  info.uuid = schema::new_uuid();
  info.participant = recording ? (o.participant.empty() ? recording->info.participant : o.participant) : participant;
  info.demographics_json = setup.demographics_json;
  if (cb) record_counterbalance(*cb, info);
  if (recording) copy_counterbalance(recording->info, info);
  info.started_at = schema::utc_now_iso8601();
  info.status = schema::SessionStatus::running;
  info.seed = seed;
  info.design = config.design;
  info.config_json = to_json(config).dump();
  info.mode = recording ? "replay" : o.headless ? "headless" : "window";
  if (observer_config) info.observer_json = to_json(*observer_config).dump();
  if (recording) info.observer_json = nlohmann::json{{"replay", o.replay_path}, {"session", recording->info.uuid}}.dump();
  info.software_version = kVersion;
  info.stimulus_set_name = set.summary.name;
  info.stimulus_set_hash = set.summary.hash;
  info.walkers_json = set.summary.walker_metadata;
  auto d = schema::SessionDb::create(o.db, info, p.plan);
  if (!d) return d.error();
  p.db.emplace(std::move(*d));
  p.config = config;
  p.created = true;
  return Ok{};
}

// Runs the prepared session to its end, headless or in the window; the exit code.
int run_prepared_session(const ExperimentOptions& o, const WindowHooks& window, WindowRequest wr,
                         const SessionStimuli& set, PreparedSession& p, const Recording* recording,
                         const std::string& responder, std::ostream& out, std::ostream& err) {
  schema::SessionDb& db = *p.db;
  SessionLog log(db, responder);
  // The screens show the participant's id where the texts say {participant}.
  const StudyConfig shown = with_participant(p.config, p.info.participant);
  TrialScheduler scheduler(shown, p.plan, log, p.resume);
  install_signal_handlers();
  int rc = 0;
  std::optional<ReplayResponder> rep;
  std::optional<ObserverResponder> obs;
  Responder* answerer = nullptr;  // null: a person answers (windowed)
  if (recording) answerer = &rep.emplace(recording->attempts);
  else if (p.observer) answerer = &obs.emplace(*p.observer);
  SessionEnd end{db, scheduler, p.config, p.plan, o.db, out, err};
  if (o.headless) {
    HeadlessOptions ho;
    ho.start_s = p.start_s;
    ho.time_scale = o.realtime ? o.time_scale : 0.0;
    ho.stop = &g_stop;
    Status s = run_headless(scheduler, *answerer, ho);
    if (!s) {
      err << "plm-experiment: " << s.error().to_string() << "\n";
      rc = 1;
    }
  } else {
    auto on_display = [&](const DisplayReport& d) {
      db.set_display(d.gl_vendor, d.gl_renderer, d.width, d.height, d.refresh_hz);
      // The pre-session check's measurements and the stimulus size, at every start.
      record_session_check(db, d.stimulus_size_json, d.check, p.config.check, err);
    };
    wr.start_s = p.start_s;  // a resumed session's clock continues where it stopped
    // The X server went away: the front end has aborted the scheduler; record the end.
    wr.on_display_lost = [&] { return end.finish(0); };
    // A person whose answers are not recorded yet fills in the participant form first.
    std::optional<InputError> form_error;
    wr.participant_form = !answerer && p.info.demographics_json.empty() && !p.config.demographics.empty();
    wr.on_form_done = [&](const std::string& json) {
      Status s = db.set_demographics(json);
      if (!s) form_error = s.error();
      return s;
    };
    const size_t events_before = event_count(db);
    // A windowed session always opens the frames (session_needs_frames).
    auto r = window.run_session(wr, *set.frames, shown, scheduler, answerer, on_display, g_stop);
    if (!r) {
      if (!started_since(db, events_before)) {
        // Nothing was shown: leave the database as it was before this run.
        if (p.created) {
          p.db.reset();
          remove_database(o.db);
        } else {
          db.set_status(p.info.status, p.info.ended_at);
        }
        return bad(err, r.error());
      }
      if (!scheduler.finished()) scheduler.abort(0, "window: " + r.error().message);
      db.set_status(schema::SessionStatus::aborted, schema::utc_now_iso8601());
      return bad(err, r.error());
    }
    if (scheduler.sink_error()) {
      err << "plm-experiment: " << scheduler.sink_error()->to_string() << "\n";
      rc = 1;
    } else if (form_error) {
      err << "plm-experiment: " << form_error->to_string() << "\n";
      rc = 1;
    }
  }
  if (!scheduler.finished()) scheduler.abort(0, "front end returned early");
  if (recording && rc == 0) return end.compare_replay(recording->attempts, o.replay_path, o.headless);
  const int code = end.finish(rc);
  // Completed: the session's tidy CSV beside its database (experiment/session_csv.h).
  return code == 0 ? finish_session_csv(db, p.config, out, err) : code;
}

// A session from the options: checks, the database (new, resumed or
// refused), the run and its summary.
int run_session(const ExperimentOptions& o, const WindowHooks& window, const WindowRequest& wr,
                StudyConfig config, std::ostream& out, std::ostream& err) {
  if (auto usage = session_usage_error(o, window)) {
    err << *usage << "\n";
    return 2;
  }
  std::optional<ObserverConfig> observer_config;
  if (!o.simulate_path.empty()) {
    auto c = load_observer_config(o.simulate_path);
    if (!c) return bad(err, c.error());
    observer_config = *c;
  }
  auto set = open_session_stimuli(o.stimuli, session_needs_frames(o, observer_config));
  if (!set) return bad(err, set.error());
  // A replay takes the recorded session's configuration, seed and plan.
  std::optional<Recording> recording;
  if (!o.replay_path.empty()) {
    auto r = read_recording(o.replay_path, set->summary);
    if (!r) return bad(err, r.error());
    recording = std::move(*r);
    config = recording->config;
  }
  auto setup = participant_setup(o, config, observer_config, recording ? &*recording : nullptr);
  if (!setup) return bad(err, setup.error());
  // One writer per database for the whole session (a second one is refused).
  auto lock = SessionLock::acquire(o.db);
  if (!lock) return bad(err, lock.error());
  const std::string responder = responder_of(recording.has_value(), observer_config.has_value());
  auto exists = database_in_the_way(o, err);
  if (!exists) return bad(err, exists.error());
  PreparedSession p;
  const Recording* rec = recording ? &*recording : nullptr;
  Status opened = *exists ? resume_session(o, *set, responder, observer_config, p, out, err)
                          : create_session(o, *set, config, observer_config, rec, *setup, p);
  if (!opened) return bad(err, opened.error());
  return run_prepared_session(o, window, wr, *set, p, rec, responder, out, err);
}

}  // namespace

int run_experiment(const ExperimentOptions& o, const WindowHooks& window, std::ostream& out, std::ostream& err) {
  if (!o.write_config.empty()) return write_default_config(o, out, err);
  StudyConfig config;
  if (!o.config_path.empty()) {
    auto c = load_study_config(o.config_path);
    if (!c) return bad(err, c.error());
    config = *c;
  }
  auto wr = window_request(o, config);
  if (!wr) return bad(err, wr.error());
  if (o.check) return run_check_tool(o, window, *wr, config, out, err);
  if (!o.preview.empty() || o.benchmark_frames > 0) return run_window_tool(o, window, *wr, config, err);
  return run_session(o, window, *wr, config, out, err);
}

}  // namespace plm::experiment
