#include "serve/online_session.h"

#include <algorithm>

#include "experiment/screen_text.h"
#include "experiment/session_csv.h"
#include "experiment/session_log.h"

namespace plm::serve {

// Named, not anonymous: OnlineSession::Core holds one (an anonymous type in a
// member is a warning once the file is part of a unity batch).
namespace online_session_detail {

// Passes records to the session log and keeps the last attempt, so that the
// reply is what the scheduler recorded.
class CapturingSink : public experiment::AttemptSink {
 public:
  explicit CapturingSink(experiment::AttemptSink& inner) : inner_(inner) {}
  Status record(const schema::AttemptRecord& a) override {
    Status s = inner_.record(a);
    if (s) last = a;
    return s;
  }
  Status event(const schema::EventRecord& e) override { return inner_.event(e); }
  std::optional<schema::AttemptRecord> last;

 private:
  experiment::AttemptSink& inner_;
};

}  // namespace online_session_detail

namespace {

// The texts as the screens show them: "{participant}" replaced (the recorded
// configuration keeps the placeholder), as plm-experiment shows them.
experiment::StudyConfig shown_config(experiment::StudyConfig c, const std::string& participant) {
  const std::map<std::string, std::string> v{{"participant", participant}};
  for (std::string* t : {&c.texts.instructions, &c.texts.fixation, &c.texts.pause, &c.texts.end, &c.texts.form,
                         &c.texts.practice, &c.texts.break_text})
    *t = experiment::replace_placeholders(*t, v);
  return c;
}

nlohmann::json optional_ms(const std::optional<double>& s) {
  return s ? nlohmann::json(*s * 1000.0) : nlohmann::json(nullptr);
}

}  // namespace

struct OnlineSession::Core {
  experiment::SessionLock lock;
  schema::SessionDb db;
  experiment::SessionLog log;
  online_session_detail::CapturingSink sink;
  experiment::TrialScheduler scheduler;

  Core(OpenedSession& o, const experiment::StudyConfig& shown)
      : lock(std::move(*o.lock)),
        db(std::move(*o.db)),
        log(db, "person"),
        sink(log),
        scheduler(shown, o.plan, sink, o.resume) {}
};

SessionSummary summarise(schema::SessionStatus status, const std::vector<schema::AttemptRecord>& attempts) {
  SessionSummary s;
  s.status = status;
  for (const auto& a : attempts) {
    if (a.practice) continue;
    if (a.outcome == schema::Outcome::timeout) ++s.timeouts;
    if (a.outcome != schema::Outcome::answered) continue;
    ++s.answered;
    if (a.second_click_s) s.rt_s.push_back(*a.second_click_s);
  }
  return s;
}

OnlineSession::OnlineSession(OpenedSession opened, const OnlineConfig& online, const BrowserDisplay& display)
    : online_(online),
      config_(shown_config(opened.config, opened.info.participant)),
      now_(opened.start_s),
      refresh_period_s_(display.refresh_hz >= 20 && display.refresh_hz <= 500 ? 1.0 / display.refresh_hz : 1.0 / 60) {
  attempts_ = opened.recorded;
  for (const auto& a : opened.recorded) recorded_[{a.practice, a.trial, a.attempt}] = a;
  core_ = std::make_unique<Core>(opened, config_);
  // The page's display in the session row, as the lab records its window's.
  core_->db.set_display("browser", display.renderer, display.width, display.height, display.refresh_hz);
  core_->scheduler.start(now_);
}

OnlineSession::~OnlineSession() = default;

void OnlineSession::advance_fixation() {
  if (!core_) return;
  auto& s = core_->scheduler;
  while (!s.finished() && s.screen().kind == experiment::ScreenKind::fixation) {
    fixation_text_ = s.screen().text;
    const auto deadline = s.next_deadline();
    now_ = deadline ? std::max(now_, *deadline) : now_;
    s.update(now_);
  }
}

std::string OnlineSession::screen_id() const {
  if (!core_) return "end";
  const experiment::ScreenState s = core_->scheduler.screen();
  return std::string(experiment::to_string(s.kind)) + "-" + (s.practice ? "p" : "r") + std::to_string(s.trial) +
         "-" + std::to_string(s.attempt) + "-" +
         std::to_string(core_->scheduler.answered() + core_->scheduler.practice_answered());
}

nlohmann::json OnlineSession::screen_json() {
  advance_fixation();
  if (!core_ || core_->scheduler.finished()) {
    finish();
    return end_;
  }
  const experiment::ScreenState s = core_->scheduler.screen();
  nlohmann::json j{{"kind", experiment::to_string(s.kind)},
                   {"screen_id", screen_id()},
                   {"practice", s.practice},
                   {"trials_remaining", s.trials_remaining}};
  if (s.kind != experiment::ScreenKind::trial) {
    j["text"] = s.text;
    return j;
  }
  j["fixation"] = {{"text", fixation_text_}, {"seconds", config_.fixation_s}};
  j["trial"] = {{"trial", s.trial},     {"attempt", s.attempt},
                {"slot", s.slot},       {"walkers", s.walkers},
                {"phases", s.phases},   {"time_limit_s", config_.time_limit_s}};
  return j;
}

nlohmann::json OnlineSession::answer_json(const schema::AttemptRecord& r, const std::string& attempt_id) const {
  nlohmann::json chosen = nlohmann::json::array();
  if (r.outcome == schema::Outcome::answered) chosen = {r.chosen_1, r.chosen_2};
  return {{"attempt_id", attempt_id},         {"committed", true},
          {"practice", r.practice},           {"trial", r.trial},
          {"attempt", r.attempt},             {"slot", r.slot},
          {"outcome", schema::to_string(r.outcome)}, {"chosen", chosen},
          {"first_click_ms", optional_ms(r.first_click_s)}, {"rt_ms", optional_ms(r.second_click_s)},
          {"frames_dropped", r.frames_dropped}};
}

ApiReply OnlineSession::screen() {
  std::lock_guard<std::mutex> g(m_);
  return {200, screen_json()};
}

ApiReply OnlineSession::proceed(const std::string& id) {
  std::lock_guard<std::mutex> g(m_);
  advance_fixation();
  if (core_ && !core_->scheduler.finished() && id == screen_id() &&
      experiment::is_message_screen(core_->scheduler.screen().kind)) {
    core_->scheduler.proceed(now_);
    after_attempt();
  }
  return {200, screen_json()};
}

void OnlineSession::feed(const AttemptReport& r) {
  auto& s = core_->scheduler;
  const experiment::ScreenState shown = s.screen();
  const double onset = now_;
  auto at = [&](double ms) { return onset + (ms - r.onset_ms) / 1000.0; };
  auto same_trial = [&] {
    const auto now = s.screen();
    return !s.finished() && now.kind == experiment::ScreenKind::trial && now.trial == shown.trial &&
           now.attempt == shown.attempt && now.practice == shown.practice;
  };
  s.frame_presented(onset, refresh_period_s_);
  // Frames and clicks in time order; input between frames at its own time.
  size_t f = 0;
  for (const ClickReport& c : r.clicks) {
    for (; f < r.frames_ms.size() && r.frames_ms[f] <= c.t_ms && same_trial(); ++f) {
      s.update(at(r.frames_ms[f]));
      if (same_trial()) s.frame_presented(at(r.frames_ms[f]), refresh_period_s_);
    }
    if (!same_trial()) break;
    s.update(at(c.t_ms));
    if (!same_trial()) break;
    s.select(c.position, at(c.t_ms), c.input);
    now_ = at(c.t_ms);
  }
  for (; f < r.frames_ms.size() && same_trial(); ++f) {
    s.update(at(r.frames_ms[f]));
    if (same_trial()) s.frame_presented(at(r.frames_ms[f]), refresh_period_s_);
  }
  // The page gave up at its limit: the scheduler's own limit decides the timeout.
  if (same_trial()) s.update(onset + config_.time_limit_s + 1e-6);
  now_ = std::max(now_, s.screen().entered_s);
}

ApiReply OnlineSession::submit(const AttemptReport& r) {
  std::lock_guard<std::mutex> g(m_);
  if (auto it = answers_.find(r.attempt_id); it != answers_.end()) return {200, it->second};
  if (auto it = recorded_.find({r.practice, r.trial, r.attempt}); it != recorded_.end())
    return {200, answer_json(it->second, r.attempt_id)};
  advance_fixation();
  if (!core_ || core_->scheduler.finished())
    return {409, {{"error", "finished"}, {"message", "the session has ended"}, {"screen", screen_json()}}};
  const experiment::ScreenState s = core_->scheduler.screen();
  if (s.kind != experiment::ScreenKind::trial || s.practice != r.practice || s.trial != r.trial ||
      s.attempt != r.attempt || s.slot != r.slot)
    return {409, {{"error", "stale"}, {"message", "not the trial attempt being shown"}, {"screen", screen_json()}}};
  core_->sink.last.reset();
  feed(r);
  if (core_->scheduler.sink_error()) {
    const std::string why = core_->scheduler.sink_error()->to_string();
    finish();
    return api_error(503, "storage", "the session could not be saved: " + why);
  }
  if (!core_->sink.last) return api_error(500, "internal", "the scheduler recorded no attempt");
  const schema::AttemptRecord rec = *core_->sink.last;
  recorded_[{rec.practice, rec.trial, rec.attempt}] = rec;
  attempts_.push_back(rec);
  nlohmann::json answer = answer_json(rec, r.attempt_id);
  answers_[r.attempt_id] = answer;
  after_attempt();
  return {200, answer};
}

void OnlineSession::after_attempt() {
  if (core_ && core_->scheduler.finished()) finish();
}

void OnlineSession::finish() {
  if (!core_) return;
  auto& s = core_->scheduler;
  if (!s.finished()) s.abort(now_, "server: session ended");
  status_ = s.final_status();
  core_->db.set_status(status_, schema::utc_now_iso8601());
  // The lab's per-session CSV beside the database (experiment/session_csv.h).
  if (status_ == schema::SessionStatus::completed && config_.session_csv) experiment::write_session_csv(core_->db);
  end_ = {{"kind", "end"}, {"screen_id", "end"}, {"status", schema::to_string(status_)}, {"text", config_.texts.end}};
  if (status_ == schema::SessionStatus::completed)
    end_["completion"] = {{"code", online_.completion_code}, {"url", online_.completion_url}};
  core_.reset();
}

ApiReply OnlineSession::page_event(const std::string& kind, nlohmann::json detail) {
  std::lock_guard<std::mutex> g(m_);
  if (!core_ || core_->scheduler.finished()) return api_error(409, "finished", "the session has ended");
  detail["screen_id"] = screen_id();
  if (Status s = core_->log.event({now_, schema::utc_now_iso8601(), kind, detail.dump()}); !s)
    return api_error(503, "storage", "the event could not be saved: " + s.error().to_string());
  return {200, {{"kind", kind}, {"t_s", now_}}};
}

void OnlineSession::stop(const std::string& detail) {
  std::lock_guard<std::mutex> g(m_);
  if (!core_) return;
  // Not the scheduler's abort: the attempt on screen is not ended, so the
  // page's answer to it still counts after a restart.
  core_->db.append_event({now_, schema::utc_now_iso8601(), "server_stop", detail});
  core_->db.set_status(schema::SessionStatus::aborted, schema::utc_now_iso8601());
  status_ = schema::SessionStatus::aborted;
  end_ = {{"kind", "end"}, {"screen_id", "end"}, {"status", "aborted"}, {"text", ""}};
  core_.reset();
}

SessionSummary OnlineSession::summary() {
  std::lock_guard<std::mutex> g(m_);
  return summarise(status_, attempts_);
}

bool OnlineSession::finished() {
  std::lock_guard<std::mutex> g(m_);
  return !core_;
}

}  // namespace plm::serve
