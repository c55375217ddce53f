#include "serve/session_registry.h"

#include <algorithm>
#include <filesystem>

#include "schema/pg_connection.h"
#include "schema/session_storage.h"
#include "serve/secret.h"

namespace plm::serve {
namespace fs = std::filesystem;
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

void SessionRegistry::scan_folder() {
  if (schema::is_postgresql_url(study_.dir)) return scan_database();
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(study_.dir, ec)) {
    if (e.path().extension() != ".sqlite") continue;
    auto db = schema::SessionDb::open_read_only(e.path().string());
    if (!db) {
      ++unreadable_;
      continue;
    }
    auto info = db->session();
    auto att = db->attempts();
    if (!info || !att) {
      ++unreadable_;
      continue;
    }
    earlier_[info->participant] = summarise(info->status, *att);
  }
}

// The sessions of earlier runs in a PostgreSQL database (--db URL), as
// scan_folder reads a folder's files.
void SessionRegistry::scan_database() {
  auto db = schema::open_storage_read_only(study_.dir);
  if (!db) {
    ++unreadable_;
    return;
  }
  auto uuids = (*db)->session_uuids();
  if (!uuids) {
    ++unreadable_;
    return;
  }
  for (const std::string& u : *uuids) {
    auto info = (*db)->session(u);
    auto att = (*db)->attempts(u);
    if (!info || !att) {
      ++unreadable_;
      continue;
    }
    earlier_[info->participant] = summarise(info->status, *att);
  }
}

// The running session of a participant (refreshed as used), or null; a
// session that ended in this run is dropped (a new start decides on the file).
std::shared_ptr<OnlineSession> SessionRegistry::running_of(const std::string& participant, std::string& token) {
  std::lock_guard<std::mutex> g(m_);
  auto t = token_of_.find(participant);
  if (t == token_of_.end()) return nullptr;
  Live& live = by_token_.at(t->second);
  if (live.session->finished()) {
    earlier_[participant] = live.session->summary();
    by_token_.erase(t->second);
    token_of_.erase(t);
    return nullptr;
  }
  live.last_used = Clock::now();
  token = t->second;
  return live.session;
}

// The participant's lock for opening and closing their file, made on first use.
// Kept for the server's life: a few dozen bytes a participant.
std::shared_ptr<std::mutex> SessionRegistry::opening_lock(const std::string& participant) {
  std::lock_guard<std::mutex> g(m_);
  std::shared_ptr<std::mutex>& lock = opening_[participant];
  if (!lock) lock = std::make_shared<std::mutex>();
  return lock;
}

ApiReply SessionRegistry::start(const SessionIds& ids, const BrowserDisplay& display) {
  std::shared_lock<std::shared_mutex> gate(open_gate_);
  const std::shared_ptr<std::mutex> lock = opening_lock(ids.participant);
  std::lock_guard<std::mutex> opening(*lock);
  std::string token;
  if (auto s = running_of(ids.participant, token))
    return {200, {{"token", token}, {"resumed", true}, {"screen", s->screen().body}}};
  OpenOutcome o = open_session(study_, ids);
  if (o.refusal) {
    ApiReply r = api_error(o.refusal->status, o.refusal->code, o.refusal->message);
    if (o.refusal->code == "completed")
      r.body["completion"] = {{"code", study_.online.completion_code}, {"url", study_.online.completion_url}};
    return r;
  }
  const bool resumed = o.session->resumed;
  auto session = std::make_shared<OnlineSession>(std::move(*o.session), study_.online, display);
  token = random_token();
  {
    std::lock_guard<std::mutex> g(m_);
    by_token_[token] = Live{session, ids.participant, Clock::now()};
    token_of_[ids.participant] = token;
    earlier_.erase(ids.participant);
  }
  return {resumed ? 200 : 201, {{"token", token}, {"resumed", resumed}, {"screen", session->screen().body}}};
}

std::shared_ptr<OnlineSession> SessionRegistry::find(const std::string& token) {
  std::lock_guard<std::mutex> g(m_);
  auto it = by_token_.find(token);
  if (it == by_token_.end()) return nullptr;
  it->second.last_used = Clock::now();
  return it->second.session;
}

std::vector<SessionListing> SessionRegistry::list() {
  std::vector<std::pair<std::string, std::shared_ptr<OnlineSession>>> live;
  std::vector<SessionListing> out;
  {
    std::lock_guard<std::mutex> g(m_);
    for (const auto& [p, s] : earlier_) out.push_back({p, s, false});
    for (const auto& [t, l] : by_token_) live.emplace_back(l.participant, l.session);
  }
  // Each session's own lock, not the registry's: a slow commit delays only its line.
  for (const auto& [p, s] : live) out.push_back({p, s->summary(), true});
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.participant < b.participant; });
  return out;
}

nlohmann::json SessionRegistry::progress() {
  const std::vector<SessionListing> all = list();
  int running = 0, completed = 0, aborted = 0, trials = 0, timeouts = 0, in_memory = 0;
  std::vector<double> rts;
  for (const auto& l : all) {
    const SessionSummary& s = l.summary;
    running += s.status == schema::SessionStatus::running;
    completed += s.status == schema::SessionStatus::completed;
    aborted += s.status == schema::SessionStatus::aborted || s.status == schema::SessionStatus::crashed;
    trials += s.answered;
    timeouts += s.timeouts;
    in_memory += l.in_memory;
    rts.insert(rts.end(), s.rt_s.begin(), s.rt_s.end());
  }
  int unreadable = 0;
  {
    std::lock_guard<std::mutex> g(m_);
    unreadable = unreadable_;
  }
  return {{"sessions",
           {{"started", all.size()}, {"running", running}, {"completed", completed}, {"aborted", aborted},
            {"in_memory", in_memory}}},
          {"trials", {{"answered", trials}, {"timeouts", timeouts}}},
          {"median_rt_ms", rts.empty() ? nlohmann::json(nullptr) : nlohmann::json(median(rts) * 1000.0)},
          {"unreadable_files", unreadable}};
}

int SessionRegistry::evict_idle(Clock::duration idle, Clock::time_point now) {
  std::vector<std::string> idle_participants;
  {
    std::lock_guard<std::mutex> g(m_);
    for (const auto& [t, l] : by_token_)
      if (now - l.last_used >= idle) idle_participants.push_back(l.participant);
  }
  const std::string detail =
      "idle: evicted from memory after " + std::to_string(std::chrono::duration_cast<std::chrono::seconds>(idle).count()) +
      " s without a request";
  int evicted = 0;
  for (const std::string& participant : idle_participants) {
    // Under the participant's lock: coming back meanwhile, they wait until
    // the file is closed and its lock released, then resume it.
    std::shared_lock<std::shared_mutex> gate(open_gate_);
    const std::shared_ptr<std::mutex> lock = opening_lock(participant);
    std::lock_guard<std::mutex> opening(*lock);
    std::shared_ptr<OnlineSession> session;
    {
      std::lock_guard<std::mutex> g(m_);
      auto t = token_of_.find(participant);
      if (t == token_of_.end()) continue;  // evicted or ended meanwhile
      auto it = by_token_.find(t->second);
      if (now - it->second.last_used < idle) continue;  // used again meanwhile
      session = it->second.session;
      // Counted as before until it is stopped (the progress does not dip).
      earlier_[participant] = session->summary();
      by_token_.erase(it);
      token_of_.erase(t);
    }
    session->stop(detail);
    std::lock_guard<std::mutex> g(m_);
    earlier_[participant] = session->summary();
    ++evicted;
  }
  return evicted;
}

void SessionRegistry::stop_all() {
  std::unique_lock<std::shared_mutex> gate(open_gate_);
  std::lock_guard<std::mutex> g(m_);
  for (auto& [t, l] : by_token_) l.session->stop();
}

}  // namespace plm::serve
