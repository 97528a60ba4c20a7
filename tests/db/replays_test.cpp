// Replays of stored demos (schema 9): linked to the demo, every tick kept.
#include <gtest/gtest.h>

#include "tests/db/store_fixture.hpp"

namespace bc::db {
namespace {

ReplayTick Tick(int i) {
  ReplayTick t;
  t.index = i;
  t.t_ms = 100 * i;
  for (int j = 0; j < kJointCount; ++j) {
    t.read[j] = 0.01 * i + j;
    t.command[j] = 0.02 * i - j;
  }
  t.frame.rgb.fill(static_cast<std::uint8_t>(i));
  return t;
}

TEST_F(StoreTest, AReplayKeepsItsTicksAndReportLinkedToItsDemo) {
  Store store(PathIn("s.db"));
  const std::int64_t demo = store.BeginDemo(SampleDemo())->id();
  ReplayInfo info;
  info.demo_id = demo;
  info.driver = "rehearsal";
  info.clock = "wall";
  info.seed = 42;
  info.config = "{\"driver\":\"rehearsal\"}";
  info.id = store.BeginReplay(info);
  EXPECT_EQ(store.GetReplay(info.id).status, "running");
  for (int i = 0; i < 3; ++i) store.AppendReplayTick(info.id, Tick(i));
  info.status = "complete";
  info.frame_count = 3;
  info.late_ticks = 1;
  info.worst_period_ms = 123.5;
  info.report = "{\"rms_rad\":0.01}";
  store.FinishReplay(info);
  const ReplayInfo back = store.GetReplay(info.id);
  EXPECT_EQ(back.demo_id, demo);
  EXPECT_EQ(back.driver, "rehearsal");
  EXPECT_EQ(back.status, "complete");
  EXPECT_EQ(back.frame_count, 3);
  EXPECT_EQ(back.late_ticks, 1);
  EXPECT_EQ(back.worst_period_ms, 123.5);
  EXPECT_EQ(back.seed, 42u);
  EXPECT_EQ(back.report, info.report);
  const std::vector<ReplayTick> ticks = store.LoadReplayTicks(info.id);
  ASSERT_EQ(ticks.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(ticks[i].read, Tick(i).read);
    EXPECT_EQ(ticks[i].command, Tick(i).command);
    EXPECT_EQ(ticks[i].frame.rgb, Tick(i).frame.rgb);
  }
  EXPECT_EQ(store.ListReplays(demo).size(), 1u);
  EXPECT_TRUE(store.ListReplays(demo + 1).empty());
  EXPECT_THROW(store.GetReplay(info.id + 1), StoreError);
  ReplayInfo orphan = info;
  orphan.demo_id = demo + 100;
  EXPECT_THROW(store.BeginReplay(orphan), StoreError) << "a replay needs its demo";
}

}  // namespace
}  // namespace bc::db
