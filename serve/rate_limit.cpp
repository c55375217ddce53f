#include "serve/rate_limit.h"

#include <algorithm>

namespace plm::serve {
namespace {
// Past this many addresses the full buckets are dropped at once, before the next sweep.
constexpr size_t kMaxAddresses = 100000;
}  // namespace

RateLimiter::RateLimiter(double per_minute, double burst)
    : per_second_(per_minute / 60.0), burst_(std::max(1.0, burst)) {}

double RateLimiter::refilled(const Bucket& b, Clock::time_point now) const {
  const double elapsed = std::chrono::duration<double>(now - b.at).count();
  return std::min(burst_, b.tokens + std::max(0.0, elapsed) * per_second_);
}

std::optional<double> RateLimiter::take(const std::string& address, Clock::time_point now) {
  if (per_second_ <= 0) return std::nullopt;
  std::lock_guard<std::mutex> g(m_);
  if (buckets_.size() >= kMaxAddresses) {
    std::erase_if(buckets_, [&](const auto& e) { return refilled(e.second, now) >= burst_; });
  }
  auto [it, fresh] = buckets_.try_emplace(address, Bucket{burst_, now});
  Bucket& b = it->second;
  b.tokens = refilled(b, now);
  b.at = now;
  if (b.tokens >= 1.0) {
    b.tokens -= 1.0;
    return std::nullopt;
  }
  return (1.0 - b.tokens) / per_second_;
}

void RateLimiter::forget_idle(Clock::time_point now) {
  std::lock_guard<std::mutex> g(m_);
  std::erase_if(buckets_, [&](const auto& e) { return refilled(e.second, now) >= burst_; });
}

size_t RateLimiter::addresses() {
  std::lock_guard<std::mutex> g(m_);
  return buckets_.size();
}

}  // namespace plm::serve
