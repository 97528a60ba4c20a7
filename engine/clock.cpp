#include "engine/clock.hpp"

#include <algorithm>
#include <thread>

namespace bc {

namespace {
class SteadyTime final : public TimeSource {
 public:
  TimePoint Now() const override { return std::chrono::steady_clock::now(); }
  void SleepUntil(TimePoint t) override { std::this_thread::sleep_until(t); }
};

TimeSource& Steady() {
  static SteadyTime time;  // stateless: shared by every WallClock
  return time;
}
}  // namespace

WallClock::WallClock(std::chrono::milliseconds period) : WallClock(period, Steady()) {}

WallClock::WallClock(std::chrono::milliseconds period, TimeSource& time)
    : period_(period), time_(time), start_(time.Now()), next_(start_), last_tick_(start_) {}

std::int64_t WallClock::NowMs() const {
  return std::chrono::duration_cast<std::chrono::milliseconds>(time_.Now() - start_).count();
}

void WallClock::Restart() {
  start_ = time_.Now();
  next_ = start_;
  last_tick_ = start_;
  first_ = true;
  late_ticks_ = 0;
  worst_period_ms_.reset();
}

bool WallClock::WaitNextTick() {
  if (first_) {
    first_ = false;
    last_tick_ = time_.Now();
    next_ = last_tick_ + period_;
    return true;
  }
  if (time_.Now() < next_) time_.SleepUntil(next_);
  // The tick starts now: after the previous tick's work and the sleep, either
  // of which may have run long.
  const TimePoint now = time_.Now();
  const double period_ms = std::chrono::duration<double, std::milli>(now - last_tick_).count();
  worst_period_ms_ = std::max(worst_period_ms_.value_or(0.0), period_ms);
  last_tick_ = now;
  const auto behind = now - next_;
  if (behind > period_ / 10) {  // more than 10% of a period behind
    // This tick, and one more for every whole period it missed besides.
    late_ticks_ += 1 + static_cast<int>(behind / period_);
    next_ = now + period_;
    return false;
  }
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
