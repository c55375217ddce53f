#include "serve/session_registry.h"

#include <algorithm>
#include <filesystem>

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

ApiReply SessionRegistry::start(const SessionIds& ids, const BrowserDisplay& display) {
  std::lock_guard<std::mutex> g(m_);
  if (auto t = token_of_.find(ids.participant); t != token_of_.end()) {
    auto& s = by_token_.at(t->second);
    if (!s->finished()) return {200, {{"token", t->second}, {"resumed", true}, {"screen", s->screen().body}}};
    // Ended in this run: a completed session is refused below, as one found in the folder.
    by_token_.erase(t->second);
    token_of_.erase(t);
  }
  OpenOutcome o = open_session(study_, ids);
  if (o.refusal) {
    ApiReply r = api_error(o.refusal->status, o.refusal->code, o.refusal->message);
    if (o.refusal->code == "completed")
      r.body["completion"] = {{"code", study_.online.completion_code}, {"url", study_.online.completion_url}};
    return r;
  }
  const bool resumed = o.session->resumed;
  auto session = std::make_shared<OnlineSession>(std::move(*o.session), study_.online, display);
  const std::string token = random_token();
  by_token_[token] = session;
  token_of_[ids.participant] = token;
  earlier_.erase(ids.participant);
  return {resumed ? 200 : 201, {{"token", token}, {"resumed", resumed}, {"screen", session->screen().body}}};
}

std::shared_ptr<OnlineSession> SessionRegistry::find(const std::string& token) {
  std::lock_guard<std::mutex> g(m_);
  auto it = by_token_.find(token);
  return it == by_token_.end() ? nullptr : it->second;
}

nlohmann::json SessionRegistry::progress() {
  std::vector<SessionSummary> all;
  {
    std::lock_guard<std::mutex> g(m_);
    for (const auto& [p, s] : earlier_) all.push_back(s);
    for (const auto& [t, s] : by_token_) all.push_back(s->summary());
  }
  int running = 0, completed = 0, aborted = 0, trials = 0, timeouts = 0;
  std::vector<double> rts;
  for (const auto& s : all) {
    running += s.status == schema::SessionStatus::running;
    completed += s.status == schema::SessionStatus::completed;
    aborted += s.status == schema::SessionStatus::aborted || s.status == schema::SessionStatus::crashed;
    trials += s.answered;
    timeouts += s.timeouts;
    rts.insert(rts.end(), s.rt_s.begin(), s.rt_s.end());
  }
  return {{"sessions", {{"started", all.size()}, {"running", running}, {"completed", completed}, {"aborted", aborted}}},
          {"trials", {{"answered", trials}, {"timeouts", timeouts}}},
          {"median_rt_ms", rts.empty() ? nlohmann::json(nullptr) : nlohmann::json(median(rts) * 1000.0)},
          {"unreadable_files", unreadable_}};
}

void SessionRegistry::stop_all() {
  std::lock_guard<std::mutex> g(m_);
  for (auto& [t, s] : by_token_) s->stop();
}

}  // namespace plm::serve
