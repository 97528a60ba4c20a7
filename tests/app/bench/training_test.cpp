// The training benchmark names the GEMM backend the binary chose, and it is
// the one the engine's rule picks on this machine (gemm.hpp); both backends'
// peaks are reported beside the training they bound. Never its times.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "engine/nn/batch_trainer.hpp"
#include "engine/nn/gemm.hpp"
#include "engine/nn/network.hpp"
#include "engine/records.hpp"
#include "tests/app/cli/cli_run.hpp"
#include "tests/test_paths.hpp"

namespace bc::app {
namespace {

// One short `bench --only train --json`, shared by the tests that read it.
const nlohmann::json& TrainBench() {
  static const nlohmann::json j = nlohmann::json::parse(
      bc::testing::RunShell(std::string(bc::testing::BinaryPath()) +
                            " bench --only train --train-seconds 1 --json 2>/dev/null")
          .out,
      nullptr, false);
  return j;
}

TEST(BenchTraining, ReportsTheGemmBackendTheEngineChoosesAndBothPeaks) {
  const nlohmann::json& j = TrainBench();
  ASSERT_FALSE(j.is_discarded());
  const nlohmann::json& t = j.at("train");
  const nn::GemmBackend& here = nn::ActiveGemmBackend();
  EXPECT_EQ(t.at("gemm_backend").get<std::string>(), here.name);
  // Its reason starts as the engine's does here (the tail says who named
  // OpenBLAS's core: the station, or the environment it passed on).
  const std::string why = t.at("gemm_backend_why").get<std::string>();
  const std::string rule = nn::ChooseGemmBackend(here.openblas_core, nn::CpuIsa()).why;
  EXPECT_EQ(why.substr(0, rule.size()), rule) << why;
  const nlohmann::json& peaks = t.at("gemm_peaks_gflops");
  EXPECT_GT(peaks.at("eigen").get<double>(), 0.0);
  EXPECT_EQ(peaks.contains("openblas"), !here.openblas_core.empty());
  const double active =
      here.openblas ? peaks.at("openblas").get<double>() : peaks.at("eigen").get<double>();
  EXPECT_DOUBLE_EQ(t.at("gemm_peak_gflops").get<double>(), active);
  // The step's ratio to each peak measured in the same run.
  const double achieved = t.at("gflops_achieved").get<double>();
  EXPECT_DOUBLE_EQ(t.at("peak_fraction").get<double>(), achieved / active);
  EXPECT_DOUBLE_EQ(t.at("peak_fraction_eigen").get<double>(),
                   achieved / peaks.at("eigen").get<double>());
  EXPECT_EQ(t.contains("peak_fraction_openblas"), peaks.contains("openblas"));
  if (peaks.contains("openblas")) {
    EXPECT_DOUBLE_EQ(t.at("peak_fraction_openblas").get<double>(),
                     achieved / peaks.at("openblas").get<double>());
  }
}

// The work stated per window is the work of the frames stated per window:
// both describe the same timed steps (not the profiled ones after them).
TEST(BenchTraining, StatesTheFramesAndFlopsOfTheSameTimedSteps) {
  const nlohmann::json& j = TrainBench();
  ASSERT_FALSE(j.is_discarded());
  const nlohmann::json& t = j.at("train");
  const nn::NetShape shape = nn::NetShape::From(HyperParams{});
  const double frames = t.at("distinct_frames_per_window").get<double>();
  const double flops = nn::TrainFlops(shape, frames, 1.0, t.at("history").get<int>());
  EXPECT_NEAR(t.at("mflop_per_window").get<double>(), flops / 1e6, 1e-6) << t.dump();
  // A chunk of 16 windows of 20 frames reads at most 35 frames.
  EXPECT_LE(frames, 35.0 / 16.0 + 1e-9);
}

// An environment that names kernels narrower than the CPU's (OpenBLAS would
// take them) does not decide: the station names the fitting core first.
TEST(BenchTraining, AnOpenBlasCoreTypeThatDoesNotFitTheCpuIsReplaced) {
  const char* fits = nn::OpenBlasCoreTypeFor(nn::CpuIsa());
  if (!nn::NamesOpenBlasCore() || fits == nullptr || nn::CpuIsa() == nn::VectorIsa::kSse) {
    GTEST_SKIP() << "this build or CPU leaves OpenBLAS's core to OpenBLAS";
  }
  const std::string out =
      bc::testing::RunShell("OPENBLAS_CORETYPE=Prescott " + std::string(bc::testing::BinaryPath()) +
                            " bench --only train --train-seconds 1 --json 2>/dev/null")
          .out;
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << out;
  const nlohmann::json& t = j.at("train");
  EXPECT_EQ(t.at("gemm_backend").get<std::string>().rfind("openblas (", 0), 0u) << t.dump();
  EXPECT_NE(t.at("gemm_backend_why")
                .get<std::string>()
                .find(std::string("set OPENBLAS_CORETYPE=") + fits +
                      " before OpenBLAS loaded, in place "
                      "of Prescott from the environment"),
            std::string::npos)
      << t.dump();
}

}  // namespace
}  // namespace bc::app
