// The loop benchmark's report: its fields and what they are made of, never
// its times (a benchmark measures; the machine decides the figures).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "app/bench/bench.hpp"

namespace bc::app {
namespace {

TEST(BenchLoop, ReportsBothLoopsBeforeAndAfterTheSchedulingChange) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("bc-bench-loop-test-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const nlohmann::json out = BenchLoop(20, 20, dir.string());
  std::filesystem::remove_all(dir);

  EXPECT_EQ(out.at("record_ticks"), 20);
  EXPECT_EQ(out.at("trial_steps"), 20);
  EXPECT_GE(out.at("training_threads").get<int>(), 1);
  EXPECT_TRUE(out.at("load_average_start").is_string());
  EXPECT_TRUE(out.at("load_average_end").is_string());
  for (const char* phase : {"before", "trainers_lowered", "after"}) {
    SCOPED_TRACE(phase);
    const nlohmann::json& p = out.at(phase);
    EXPECT_GE(p.at("training_batches").get<long>(), 0);
    for (const char* loop : {"record", "trial"}) {
      SCOPED_TRACE(loop);
      const nlohmann::json& l = p.at(loop);
      EXPECT_EQ(l.at("ticks"), 20);
      for (const char* k : {"period_ms_p50", "period_ms_p99", "period_ms_max", "frame_age_ms_p50",
                            "frame_age_ms_p99", "frame_age_ms_max"}) {
        EXPECT_TRUE(l.at(k).is_number()) << k;
        EXPECT_GT(l.at(k).get<double>(), 0.0) << k;
      }
      EXPECT_LE(l.at("period_ms_p50").get<double>(), l.at("period_ms_max").get<double>());
      EXPECT_GE(l.at("late_ticks").get<int>(), 0);
      EXPECT_GE(l.at("periods_over_110ms").get<int>(), 0);
      EXPECT_TRUE(l.at("goal_met").is_boolean());
    }
    EXPECT_EQ(p.at("record").at("frames_stored"), 20);
  }
  // Before: nothing changed. After: the trainer behind every normal thread,
  // the loops real-time where the kernel lets them, or saying why not.
  EXPECT_EQ(out.at("before").at("trainer_scheduling").get<std::string>().rfind("SCHED_OTHER", 0),
            0u);
  EXPECT_EQ(out.at("before").at("record").at("loop_scheduling"), "");
  EXPECT_EQ(out.at("trainers_lowered").at("trainer_scheduling"), "SCHED_BATCH nice 19");
  EXPECT_EQ(out.at("trainers_lowered").at("trial").at("loop_scheduling"), "");
  EXPECT_EQ(out.at("after").at("trainer_scheduling"), "SCHED_BATCH nice 19");
  for (const char* loop : {"record", "trial"}) {
    const std::string s = out.at("after").at(loop).at("loop_scheduling");
    EXPECT_TRUE(s == "SCHED_FIFO priority 10" ||
                s.find("(SCHED_FIFO refused: ") != std::string::npos)
        << s;
  }
}

}  // namespace
}  // namespace bc::app
