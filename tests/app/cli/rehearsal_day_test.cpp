// A rehearsal day in CI: tools/rehearsal_day.sh walks the bring-up
// checklist (docs/hardware.md) through `--arm rehearsal`: hw check,
// calibrate, collect at 10 Hz on the wall clock, replay, train, trials,
// exports and db check, each through the station's own SSC-32U driver.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "tests/app/cli/cli_run.hpp"

namespace bc::testing {
namespace {

TEST(RehearsalDay, CalibrateCollectReplayTrainTrialsAndExportThroughTheWire) {
  namespace fs = std::filesystem;
  const fs::path script =
      fs::path(TestDataDir()).parent_path().parent_path() / "tools" / "rehearsal_day.sh";
  const fs::path dir = FreshTempFolder("rehearsal-day");
  const RunResult r = RunShell("bash " + script.string() + " " + BinaryPath() + " " + dir.string() +
                               " 2>&1 </dev/null");
  // The whole day beside the binary, where .ci/run prints its loop timing.
  std::ofstream(fs::path(BinaryPath()).parent_path() / "rehearsal-day.log") << r.out;
  ASSERT_EQ(r.code, 0) << r.out;
  // What the day's loops did on the wall clock.
  std::istringstream lines(r.out);
  std::string line;
  int demos = 0, trials = 0;
  while (std::getline(lines, line)) {
    if (line.find("late ticks") != std::string::npos || line.find("loop:") != std::string::npos) {
      std::cout << "rehearsal day: " << line << "\n";
      if (line.rfind("collect:", 0) == 0) ++demos;
      if (line.rfind("  late ticks", 0) == 0) ++trials;
    }
  }
  EXPECT_EQ(demos, 4) << r.out;
  EXPECT_EQ(trials, 2) << r.out;
  EXPECT_NE(r.out.find("saved " + (dir / "al5d-calibration.json").string()), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("recorded 4 demos (4 complete)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("replay 1 of demo 1 (rehearsal, wall clock)"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "day.hdf5"));
  EXPECT_TRUE(fs::exists(dir / "report.md"));
  EXPECT_NE(r.out.find("rehearsal day done"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace bc::testing
