#include "engine/clock.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace bc {
namespace {

using std::chrono::milliseconds;

/// Time that moves only when the test works (Advance) or the clock sleeps;
/// a sleep can be made to wake late, as a loaded scheduler does.
class FakeTime final : public TimeSource {
 public:
  TimePoint Now() const override { return now_; }
  void SleepUntil(TimePoint t) override {
    now_ = std::max(now_, t) + oversleep_;
    oversleep_ = {};
  }
  void Advance(milliseconds ms) { now_ += ms; }
  /// The next sleep wakes this long after it was asked to.
  void WakeLateBy(milliseconds ms) { oversleep_ = ms; }

 private:
  TimePoint now_{};
  TimePoint::duration oversleep_{};
};

TEST(WallClock, TicksOnScheduleAreNotLate) {
  FakeTime time;
  WallClock clock(milliseconds(100), time);
  for (int t = 0; t < 10; ++t) {
    EXPECT_TRUE(clock.WaitNextTick());
    time.Advance(milliseconds(30));  // the tick's work
  }
  EXPECT_EQ(clock.LateTicks(), 0);
  ASSERT_TRUE(clock.WorstPeriodMs());
  EXPECT_DOUBLE_EQ(*clock.WorstPeriodMs(), 100.0);
  EXPECT_EQ(clock.NowMs(), 930);
}

TEST(WallClock, OverrunOfSeveralPeriodsCountsEveryMissedTick) {
  FakeTime time;
  WallClock clock(milliseconds(100), time);
  ASSERT_TRUE(clock.WaitNextTick());   // 0 ms
  time.Advance(milliseconds(550));     // due at 100, 200, 300, 400, 500: all missed
  EXPECT_FALSE(clock.WaitNextTick());  // starts at 550
  EXPECT_EQ(clock.LateTicks(), 5);
  EXPECT_DOUBLE_EQ(*clock.WorstPeriodMs(), 550.0);
  // The schedule restarts from the late tick: no burst of catch-up ticks.
  EXPECT_TRUE(clock.WaitNextTick());
  EXPECT_EQ(clock.NowMs(), 650);
  EXPECT_EQ(clock.LateTicks(), 5);
}

TEST(WallClock, WakeUpTheSchedulerDelayedIsLate) {
  FakeTime time;
  WallClock clock(milliseconds(100), time);
  ASSERT_TRUE(clock.WaitNextTick());
  time.Advance(milliseconds(10));
  time.WakeLateBy(milliseconds(40));  // the work was short; the wake-up was not
  EXPECT_FALSE(clock.WaitNextTick());
  EXPECT_EQ(clock.NowMs(), 140);
  EXPECT_EQ(clock.LateTicks(), 1);
  EXPECT_DOUBLE_EQ(*clock.WorstPeriodMs(), 140.0);
  // Measured from the late start, the next tick is on time and a full period on.
  time.Advance(milliseconds(10));
  EXPECT_TRUE(clock.WaitNextTick());
  EXPECT_EQ(clock.NowMs(), 240);
  EXPECT_EQ(clock.LateTicks(), 1);
}

TEST(WallClock, WakeUpLateBySeveralPeriodsCountsEveryMissedTick) {
  FakeTime time;
  WallClock clock(milliseconds(100), time);
  ASSERT_TRUE(clock.WaitNextTick());
  time.WakeLateBy(milliseconds(320));  // due at 100; 200, 300 and 400 pass too
  EXPECT_FALSE(clock.WaitNextTick());
  EXPECT_EQ(clock.LateTicks(), 4);
}

TEST(WallClock, LatenessWithinATenthOfAPeriodIsOnTime) {
  FakeTime time;
  WallClock clock(milliseconds(100), time);
  ASSERT_TRUE(clock.WaitNextTick());
  time.WakeLateBy(milliseconds(9));
  EXPECT_TRUE(clock.WaitNextTick());
  EXPECT_EQ(clock.LateTicks(), 0);
  EXPECT_DOUBLE_EQ(*clock.WorstPeriodMs(), 109.0);
}

TEST(WallClock, RestartClearsTheCounts) {
  FakeTime time;
  WallClock clock(milliseconds(100), time);
  ASSERT_TRUE(clock.WaitNextTick());
  time.Advance(milliseconds(300));
  EXPECT_FALSE(clock.WaitNextTick());
  clock.Restart();
  EXPECT_EQ(clock.LateTicks(), 0);
  EXPECT_FALSE(clock.WorstPeriodMs());
  EXPECT_TRUE(clock.WaitNextTick());  // the first tick after a restart is at once
  EXPECT_FALSE(clock.WorstPeriodMs());
  EXPECT_EQ(clock.NowMs(), 0);
}

TEST(VirtualClock, IsNeverLateAndHasNoWorstPeriod) {
  VirtualClock clock;
  for (int t = 0; t < 5; ++t) EXPECT_TRUE(clock.WaitNextTick());
  EXPECT_EQ(clock.NowMs(), 400);
  EXPECT_EQ(clock.LateTicks(), 0);
  EXPECT_FALSE(clock.WorstPeriodMs());
}

}  // namespace
}  // namespace bc
