// Progress on stderr: redrawn in place on a terminal, a line now and then
// anywhere else (a file, a pipe), so `train ... 2> train.log` stays short.
#include "app/common/progress.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "tests/app/cli/cli_run.hpp"

namespace bc::app {
namespace {

int Count(const std::string& s, char c) {
  return static_cast<int>(std::count(s.begin(), s.end(), c));
}

std::string Text(int i) { return "step " + std::to_string(i); }

TEST(ProgressLine, OffATerminalWritesALineEachTenPercentAndTheLast) {
  ::testing::internal::CaptureStderr();
  {
    ProgressLine line(true, false);
    for (int i = 0; i <= 999; ++i) line.Update(Text(i), false, i / 999.0);
    line.Update(Text(1000));  // held back: too soon, no new 10%
  }                           // Done() writes it
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(Count(err, '\r'), 0) << err;
  EXPECT_EQ(Count(err, '\n'), 12) << err;  // 0%, 10% .. 100%, and the last
  EXPECT_EQ(err.substr(0, 7), "step 0\n") << err;
  EXPECT_NE(err.find("\nstep 999\n"), std::string::npos) << err;
  EXPECT_EQ(err.substr(err.size() - 10), "step 1000\n") << err;
}

TEST(ProgressLine, OffATerminalWithoutAFractionWritesTheFirstForcedAndLast) {
  ::testing::internal::CaptureStderr();
  {
    ProgressLine line(true, false);
    for (int i = 0; i < 500; ++i) line.Update(Text(i), i == 250);
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(err, "step 0\nstep 250\nstep 499\n");
}

TEST(ProgressLine, OnATerminalRedrawsInPlaceAndEndsTheLineOnce) {
  ::testing::internal::CaptureStderr();
  {
    ProgressLine line(true, true);
    line.Update("a");
    line.Update("b");  // under 200 ms: skipped
    line.Update("c", true);
    line.Done();
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(Count(err, '\r'), 2) << err;
  EXPECT_EQ(Count(err, '\n'), 1) << err;
  EXPECT_EQ(err.find('b'), std::string::npos) << err;
}

TEST(ProgressLine, DisabledWritesNothing) {
  ::testing::internal::CaptureStderr();
  {
    ProgressLine line(false, false);
    line.Update("a", true, 0.5);
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

// The real binary with stdout and stderr into a pipe: no carriage return,
// a handful of lines for a collect and a training run.
class ProgressThroughAPipe : public bc::testing::CliFixture {
 protected:
  ProgressThroughAPipe() : CliFixture("progress-pipe") {}
};

TEST_F(ProgressThroughAPipe, CollectAndTrainWriteAFewWholeLines) {
  const bc::testing::RunResult collect =
      bc::testing::Bcstation("collect --sim --count 8 --db " + db_);
  ASSERT_EQ(collect.code, 0) << collect.out;
  EXPECT_EQ(Count(collect.out, '\r'), 0) << collect.out;
  EXPECT_LE(bc::testing::Lines(collect.out), 9) << collect.out;  // 8 progress lines, 1 summary
  EXPECT_NE(collect.out.find("collect: 8/8 demos"), std::string::npos) << collect.out;

  const bc::testing::RunResult train =
      bc::testing::Bcstation("train --rep delta --demos 2 --epochs 2 --min-steps 10 --db " + db_);
  ASSERT_EQ(train.code, 0) << train.out;
  EXPECT_EQ(Count(train.out, '\r'), 0) << train.out;
  // At most 0%..100% and the last, plus the plan and its budget warning
  // before, and the two summary lines after.
  EXPECT_LE(bc::testing::Lines(train.out), 16) << train.out;
  EXPECT_LT(train.out.size(), 2000u) << train.out;
  EXPECT_NE(train.out.find("[####################] epoch"), std::string::npos)
      << train.out;  // the last
}

}  // namespace
}  // namespace bc::app
