#include "engine/clock.hpp"

#include <thread>

namespace bc {

WallClock::WallClock(std::chrono::milliseconds period)
    : period_(period), start_(SteadyClock::now()), next_(start_) {}

std::int64_t WallClock::NowMs() const {
  return std::chrono::duration_cast<std::chrono::milliseconds>(SteadyClock::now() - start_).count();
}

void WallClock::Restart() {
  start_ = SteadyClock::now();
  next_ = start_;
  first_ = true;
}

bool WallClock::WaitNextTick() {
  if (first_) {
    first_ = false;
    next_ = SteadyClock::now() + period_;
    return true;
  }
  const auto now = SteadyClock::now();
  if (now > next_ + period_ / 10) {  // more than 10% of a period behind
    next_ = now + period_;
    return false;
  }
  std::this_thread::sleep_until(next_);
  next_ += period_;
  return true;
}

bool VirtualClock::WaitNextTick() {
  if (first_) {
    first_ = false;
    return true;
  }
  now_ms_ += period_ms_;
  return true;
}

}  // namespace bc
