// `bcstation hw check` against the SSC-32U emulator: what the board will do at
// power-up (R0, the startup string), whether one tick's traffic fits the
// tick at this baud, and that QP is the commanded pulse.
#include <gtest/gtest.h>

#include <string>

#include "tests/app/cli/cli_run.hpp"
#include "tests/drivers/ssc32/ssc32_emulator.hpp"

namespace bc {
namespace {

TEST(HwCheck, ReadsR0AndTheStartupStringAndTimesATick) {
  ssc32::testing::Ssc32Emulator emu;
  emu.SetRegister(0, 1);  // startup string enabled
  emu.SetStartupString("#1P2400T500;");
  const testing::RunResult r = testing::Bcstation("hw check --port " + emu.path());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("R0 (enable register) = 1: startup string ENABLED"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("startup string: \"#1P2400T500;\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("WARNING: the startup string runs at every power-up"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("tick traffic: QP round trip"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("at 9600 baud"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not the servo's angle"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("jumper"), std::string::npos) << r.out;
}

TEST(HwCheck, HelpSaysHowTheBaudIsSet) {
  const testing::RunResult r = testing::Bcstation("hw check --help");
  EXPECT_NE(r.out.find("push button or register R4"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("jumpers"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace bc
