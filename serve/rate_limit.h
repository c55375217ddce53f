#pragma once
// A per-client-address limit on how fast sessions are created (POST
// /api/v1/sessions): a token bucket per address, refilled at `per_minute`
// and holding at most `burst`. It bounds how fast one address can fill the
// session folder and the server's memory; behind a reverse proxy every
// request comes from the proxy's address, so there the proxy's own limit
// (nginx limit_req, docs/plm-serve.md) is the one that tells clients apart.
#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace plm::serve {

class RateLimiter {
 public:
  using Clock = std::chrono::steady_clock;
  // per_minute <= 0: no limit.
  RateLimiter(double per_minute, double burst);

  // Takes one token of `address`'s bucket: nullopt when allowed, else the
  // seconds until a token is there again (for Retry-After).
  std::optional<double> take(const std::string& address, Clock::time_point now = Clock::now());
  // Forgets addresses whose bucket is full again (they are as if never seen),
  // so the table stays as large as the addresses active in the last burst/rate.
  void forget_idle(Clock::time_point now = Clock::now());
  size_t addresses();

 private:
  struct Bucket {
    double tokens;
    Clock::time_point at;
  };
  double refilled(const Bucket& b, Clock::time_point now) const;

  double per_second_, burst_;
  std::mutex m_;
  std::map<std::string, Bucket> buckets_;
};

}  // namespace plm::serve
