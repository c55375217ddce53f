#include "serve/session_store.h"

#include <filesystem>

#include "experiment/counterbalance.h"
#include "experiment/trial_plan.h"
#include "plm/version.h"
#include "schema/pg_session_db.h"
#include "serve/secret.h"
#include "stimuli/json_reader.h"

namespace plm::serve {
namespace fs = std::filesystem;
namespace {

OpenOutcome refuse(int status, std::string code, std::string message) {
  OpenOutcome o;
  o.refusal = OpenRefusal{status, std::move(code), std::move(message)};
  return o;
}

OpenOutcome storage_failure(const InputError& e) { return refuse(500, "storage", e.to_string()); }

// A seed for sessions of a study without one (recorded, so the plan can be redrawn).
long long random_seed() { return static_cast<long long>(std::stoull(random_token().substr(0, 11), nullptr, 16)); }

// Resumes the session `d` writes to (a file or a session of the database).
OpenOutcome resume(const StudyContext& study, const SessionIds& ids, Result<schema::SessionDb> d,
                   experiment::SessionLock lock) {
  if (!d) return storage_failure(d.error());
  const std::string& path = d->path();
  auto info = d->session();
  if (!info) return storage_failure(info.error());
  if (info->status == schema::SessionStatus::completed)
    return refuse(409, "completed", "participant " + ids.participant + " has completed the study already");
  if (info->mode != "online")
    return refuse(409, "not_online", "participant " + ids.participant + " has a lab session in the session folder");
  if (info->stimulus_set_hash != study.set.hash)
    return refuse(409, "other_set", "the session was recorded on another stimulus set");
  auto att = d->attempts();
  if (!att) return storage_failure(att.error());
  auto ev = d->events();
  if (!ev) return storage_failure(ev.error());
  for (const auto& e : *ev)
    if (e.kind == "plan_exhausted")
      return refuse(409, "plan_used_up", "the session's plan is used up; it cannot be continued");
  const double t = experiment::recorded_clock_end(*att, *ev);
  if (info->status == schema::SessionStatus::running) {
    // We hold the lock, so no one runs it now: the previous server died without ending it.
    if (auto s = d->append_event({t, schema::utc_now_iso8601(), "crashed", "found running at start; marked crashed"}); !s)
      return storage_failure(s.error());
    if (auto s = d->set_status(schema::SessionStatus::crashed, ""); !s) return storage_failure(s.error());
  }
  auto j = parse_json_text(info->config_json, path + ":config");
  if (!j) return storage_failure(j.error());
  auto c = experiment::study_config_from_json(*j, path + ":config");
  if (!c) return storage_failure(c.error());
  auto plan = d->plan();
  if (!plan) return storage_failure(plan.error());
  if (auto s = d->set_status(schema::SessionStatus::running, ""); !s) return storage_failure(s.error());
  OpenOutcome o;
  OpenedSession& s = o.session.emplace();
  s.lock.emplace(std::move(lock));
  s.info = *info;
  s.info.status = schema::SessionStatus::running;
  s.config = *c;
  s.plan = *plan;
  s.recorded = *att;
  s.resume = experiment::resume_point(*att);
  s.start_s = t + 1.0;
  s.resumed = true;
  s.db.emplace(std::move(*d));
  return o;
}

// The new session's record: its row and plan, drawn as plm-experiment draws
// them, or why the participant cannot have one.
struct NewSession {
  schema::SessionInfo info;
  experiment::StudyConfig config;
  std::vector<schema::PlannedScreen> plan;
};

Result<NewSession> new_session(const StudyContext& study, const SessionIds& ids, std::optional<OpenRefusal>& refusal) {
  experiment::StudyConfig config = study.config;
  auto cb = experiment::assign_counterbalance(config, study.config_path, ids.participant, std::nullopt, std::nullopt);
  if (!cb) {
    refusal = OpenRefusal{403, "not_in_study", cb.error().message};
    return cb.error();
  }
  const long long seed = *cb ? (*cb)->session_seed : config.seed ? *config.seed : random_seed();
  // Counterbalanced, the recorded configuration keeps the study's seed (as plm-experiment records it).
  config.seed = *cb ? (*cb)->study_seed : seed;
  auto plan = *cb ? experiment::make_counterbalanced_plan(config, study.set.ids(), **cb)
                  : experiment::make_study_plan(config, study.set.ids(), seed);
  if (!plan) return plan.error();
  schema::SessionInfo info;
  info.uuid = schema::new_uuid();
  info.participant = ids.participant;
  if (*cb) experiment::record_counterbalance(**cb, info);
  info.started_at = schema::utc_now_iso8601();
  info.status = schema::SessionStatus::running;
  info.seed = seed;
  info.design = config.design;
  info.config_json = experiment::to_json(config).dump();
  info.mode = "online";
  info.software_version = kVersion;
  info.stimulus_set_name = study.set.name;
  info.stimulus_set_hash = study.set.hash;
  info.walkers_json = walker_metadata(study.set);
  return NewSession{std::move(info), std::move(config), std::move(*plan)};
}

// Starts the session `d` was just created with.
OpenOutcome started(const SessionIds& ids, NewSession made, Result<schema::SessionDb> d, experiment::SessionLock lock) {
  if (!d) return storage_failure(d.error());
  // The platform's study and session ids, as given (parameterised through the schema layer).
  const std::string detail = nlohmann::json{{"study", ids.study}, {"session", ids.session}}.dump();
  if (auto s = d->append_event({0.0, schema::utc_now_iso8601(), "online_ids", detail}); !s) return storage_failure(s.error());
  OpenOutcome o;
  OpenedSession& s = o.session.emplace();
  s.lock.emplace(std::move(lock));
  s.info = std::move(made.info);
  s.config = std::move(made.config);
  s.plan = std::move(made.plan);
  s.db.emplace(std::move(*d));
  return o;
}

OpenOutcome open_file_session(const StudyContext& study, const SessionIds& ids) {
  const std::string path = session_path(study.dir, ids.participant);
  auto lock = experiment::SessionLock::acquire(path);
  if (!lock) return refuse(409, "locked", "the session is open in another process");
  std::error_code ec;
  if (fs::exists(path, ec)) return resume(study, ids, schema::SessionDb::open_for_append(path), std::move(*lock));
  std::optional<OpenRefusal> refusal;
  auto made = new_session(study, ids, refusal);
  if (refusal) return refuse(refusal->status, refusal->code, refusal->message);
  if (!made) return storage_failure(made.error());
  auto d = schema::SessionDb::create(path, made->info, made->plan);
  return started(ids, std::move(*made), std::move(d), std::move(*lock));
}

// The session in the PostgreSQL database: its connection holds the
// participant's advisory lock for as long as the session runs here, across
// every plm-serve sharing the database.
OpenOutcome claim_database_session(const StudyContext& study, const SessionIds& ids) {
  bool held_elsewhere = false;
  auto pg = schema::PgSessionDb::claim(study.dir, ids.participant, held_elsewhere);
  if (held_elsewhere) return refuse(409, "locked", "the session is running in another plm-serve process");
  if (!pg) return storage_failure(pg.error());
  auto uuid = pg->find_session();
  if (!uuid) return storage_failure(uuid.error());
  if (!uuid->empty()) {
    pg->attach(*uuid);
    return resume(study, ids, schema::SessionDb::on_engine(std::make_unique<schema::PgSessionDb>(std::move(*pg))),
                  experiment::SessionLock::held_by_storage());
  }
  std::optional<OpenRefusal> refusal;
  auto made = new_session(study, ids, refusal);
  if (refusal) return refuse(refusal->status, refusal->code, refusal->message);
  if (!made) return storage_failure(made.error());
  if (auto s = pg->create(made->info, made->plan); !s) return storage_failure(s.error());
  return started(ids, std::move(*made), schema::SessionDb::on_engine(std::make_unique<schema::PgSessionDb>(std::move(*pg))),
                 experiment::SessionLock::held_by_storage());
}

OpenOutcome open_database_session(const StudyContext& study, const SessionIds& ids) {
  OpenOutcome o = claim_database_session(study, ids);
  // No folder to write the lab's per-session CSV into: plm-analyze export makes it from the database.
  if (o.session) o.session->config.session_csv = false;
  return o;
}

}  // namespace

bool is_participant_id(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

std::string session_path(const std::string& dir, const std::string& participant) {
  return (fs::path(dir) / (participant + ".sqlite")).string();
}

OpenOutcome open_session(const StudyContext& study, const SessionIds& ids) {
  if (!is_participant_id(ids.participant)) return refuse(400, "bad_participant", "invalid participant id");
  if (schema::is_postgresql_url(study.dir)) return open_database_session(study, ids);
  return open_file_session(study, ids);
}

}  // namespace plm::serve
