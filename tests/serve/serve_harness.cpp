#include "serve_harness.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>

#include "stimuli/procedural_walker.h"

namespace serve_test {

int raw_request(int port, const std::string& request) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return 0;
  timeval tv{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return 0;
  }
  // The server may answer and close before the whole (oversized) request is sent.
  for (size_t sent = 0; sent < request.size();) {
    const ssize_t n = send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += size_t(n);
  }
  std::string got;
  char buf[4096];
  while (got.find("\r\n") == std::string::npos) {
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    got.append(buf, size_t(n));
  }
  close(fd);
  int status = 0;
  if (std::sscanf(got.c_str(), "HTTP/1.%*d %d", &status) != 1) return 0;
  return status;
}

HttpReply SimulatedParticipant::timed(const std::string& method, const std::string& path, const nlohmann::json& body) {
  const auto t0 = std::chrono::steady_clock::now();
  HttpReply r = method == "GET" ? get(port_, path) : post(port_, path, body);
  if (r.status == 0) return r;
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  latencies_ms_.push_back(ms);
  if (path == "/api/v1/sessions") start_latencies_ms_.push_back(ms);
  return r;
}

bool SimulatedParticipant::start_session() {
  for (int i = 0; i < 400; ++i) {
    HttpReply r = timed("POST", "/api/v1/sessions",
                        {{"participant", id_}, {"study", "STUDY-1"}, {"session", "S-" + id_},
                         {"display", {{"width", 1920}, {"height", 1080}, {"refresh_hz", 60.0}, {"renderer", "test"}}}});
    if (r.status == 200 || r.status == 201) {
      token_ = r.body["token"];
      screen_ = r.body["screen"];
      return true;
    }
    if (r.status != 0 && r.status < 500) {
      end_ = r.body;
      return false;
    }
    ++retries_;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

HttpReply SimulatedParticipant::with_retry(const std::string& method, const std::string& what,
                                           const nlohmann::json& body) {
  for (int i = 0; i < 400; ++i) {
    const std::string path = "/api/v1/sessions/" + token_ + "/" + what;
    HttpReply r = timed(method, path, body);
    if (r.status == 404 && r.body.value("error", "") == "unknown_session") {
      // The server restarted: start (resume) the session again, then retry.
      if (!start_session()) return r;
      continue;
    }
    if (r.status != 0 && r.status < 500) return r;
    ++retries_;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return {};
}

nlohmann::json SimulatedParticipant::attempt_report(const nlohmann::json& screen) {
  const nlohmann::json& t = screen["trial"];
  const std::array<std::string, 4> walkers = t["walkers"];
  const double limit = t["time_limit_s"];
  const auto r = observer_.respond(walkers, limit);
  const double onset = clock_ms_ + 1000.0 * screen["fixation"]["seconds"].get<double>() + 16.0;
  const double end = r.timeout ? onset + limit * 1000.0 : onset + r.second_click_s * 1000.0;
  nlohmann::json frames = nlohmann::json::array();
  for (double f = onset + 1000.0 / 60; f < end; f += 1000.0 / 60) frames.push_back(std::round(f * 100) / 100);
  nlohmann::json clicks = nlohmann::json::array();
  if (!r.timeout)
    clicks = {{{"position", r.first}, {"t_ms", onset + r.first_click_s * 1000.0}},
              {{"position", r.second}, {"t_ms", end}}};
  clock_ms_ = end + 50;
  char id[96];
  std::snprintf(id, sizeof id, "att-%s-%06d", id_.c_str(), counter_++);
  return {{"attempt_id", id}, {"practice", screen["practice"]}, {"trial", t["trial"]}, {"attempt", t["attempt"]},
          {"slot", t["slot"]}, {"onset_ms", onset}, {"frames_ms", frames}, {"clicks", clicks},
          {"timeout", r.timeout}};
}

bool SimulatedParticipant::run(int max_attempts) {
  if (token_.empty() && !start_session()) return false;
  for (int step = 0; step < 10000; ++step) {
    const std::string kind = screen_.value("kind", "");
    if (kind == "end") {
      end_ = screen_;
      return true;
    }
    if (kind == "trial") {
      if (int(acked_.size()) >= max_attempts) return true;
      const nlohmann::json report = attempt_report(screen_);
      HttpReply r = with_retry("POST", "attempts", report);
      if (r.status == 200) {
        Acknowledged a{r.body["practice"], r.body["trial"], r.body["attempt"], r.body["outcome"], "", ""};
        if (a.outcome == "answered") {
          a.chosen_1 = r.body["chosen"][0];
          a.chosen_2 = r.body["chosen"][1];
        }
        for (const auto& b : acked_) duplicates_ += b.practice == a.practice && b.trial == a.trial && b.attempt == a.attempt;
        acked_.push_back(a);
        if (ack_counter_) ++*ack_counter_;
        if (pause_ms_ > 0) std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms_));
        r = with_retry("GET", "screen", nullptr);
        if (r.status != 200) return false;
        screen_ = r.body;
      } else if (r.status == 409) {
        screen_ = r.body["screen"];  // not the attempt shown (e.g. lost before a restart): go on from the screen now
      } else {
        return false;
      }
      continue;
    }
    HttpReply r = with_retry("POST", "proceed", {{"screen_id", screen_["screen_id"]}});
    if (r.status != 200) return false;
    screen_ = r.body;
  }
  return false;
}

const plm::StimulusSet& default21_set() {
  static const plm::StimulusSet set = *plm::open_stimulus_set("default21");
  return set;
}

plm::experiment::SimulatedObserver style_observer(long long seed) {
  static const plm::experiment::ObserverConfig config = *plm::experiment::load_observer_config(
      std::string(PLM_SOURCE_DIR) + "/experiment/observers/default21-style-observer.json");
  return *plm::experiment::SimulatedObserver::create(config, default21_set(), seed);
}

std::vector<plm::schema::AttemptRecord> recorded_attempts(const std::string& db) {
  auto d = plm::schema::SessionDb::open_read_only(db);
  if (!d) return {};
  auto a = d->attempts();
  return a ? *a : std::vector<plm::schema::AttemptRecord>{};
}

int answered_trials(const std::vector<plm::schema::AttemptRecord>& a) {
  int n = 0;
  for (const auto& x : a) n += !x.practice && x.outcome == plm::schema::Outcome::answered;
  return n;
}

int unrecorded(const std::vector<Acknowledged>& acked, const std::vector<plm::schema::AttemptRecord>& rec) {
  int missing = 0;
  for (const auto& a : acked) {
    bool same = false;
    for (const auto& r : rec)
      if (r.practice == a.practice && r.trial == a.trial && r.attempt == a.attempt)
        same = plm::schema::to_string(r.outcome) == a.outcome && r.chosen_1 == a.chosen_1 && r.chosen_2 == a.chosen_2;
    missing += !same;
  }
  return missing;
}

int recorded_twice(const std::vector<plm::schema::AttemptRecord>& rec) {
  std::set<std::tuple<bool, int, int>> keys;
  int twice = 0;
  for (const auto& r : rec) twice += !keys.insert({r.practice, r.trial, r.attempt}).second;
  return twice;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t rank = size_t(std::ceil(q * double(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

}  // namespace serve_test
