// The engine's network against PyTorch: fixtures written by
// tools/make_golden.py from shared/bench/torch_ref.py's Policy.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "engine/nn/network.hpp"
#include "formats/model_file.hpp"
#include "tests/test_paths.hpp"

namespace bc::nn {
namespace {

using namespace bc::formats;

constexpr float kTorchTol = 2e-5f;  // float32 sums in a different order
const std::string kData = std::string(bc::testing::TestDataDir()) + "/nn/";

// Runs B windows of H consecutive distinct frames; frames are [B, H, 64, 64, 3].
std::vector<float> RunWindows(const ModelRecord& m, const SafeTensor& frames) {
  const int b = static_cast<int>(frames.shape[0]), h = static_cast<int>(frames.shape[1]);
  const NetShape shape = NetShape::From(m.hyper);
  Network<float> net(shape, Capacity{b * h, b * h, b, h, false});
  std::vector<const std::uint8_t*> ptrs;
  for (int i = 0; i < b * h; ++i)
    ptrs.push_back(frames.bytes.data() + std::size_t(i) * kFrameBytes);
  std::vector<int> idx(b * h);
  for (int t = 0; t < h; ++t)
    for (int w = 0; w < b; ++w) idx[t * b + w] = w * h + t;
  net.Encode(m.weights.data(), ptrs.data(), b * h);
  net.Forward(m.weights.data(), idx.data(), b, h);
  return std::vector<float>(net.Output(), net.Output() + b * shape.joints);
}

TEST(NnGolden, MatchesPyTorchPolicyOutput) {
  const ModelRecord m = ImportSafetensors(kData + "golden_policy.safetensors");
  EXPECT_EQ(m.hyper.feature, 32);
  EXPECT_EQ(m.hyper.hidden, 32);
  EXPECT_EQ(m.hyper.history, 4);
  const SafetensorsFile io = ReadSafetensors(kData + "golden_io.safetensors");
  const std::vector<float> expect = io.Find("output")->Floats();     // [B, 6] row-major
  const std::vector<float> got = RunWindows(m, *io.Find("frames"));  // [6, B] column-major
  ASSERT_EQ(got.size(), expect.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], expect[i], kTorchTol) << i;
  // The two windows differ by far more than the tolerance, so a mixed-up
  // window index would show.
  EXPECT_GT(std::abs(expect[2] - expect[8]), 20 * kTorchTol);
}

// Export here, load with torch's load_state_dict(strict=True), compare outputs.
TEST(NnGolden, ExportedModelLoadsInPyTorch) {
  const char* python = "/usr/bin/python3";
  if (std::system("/usr/bin/python3 -c 'import torch' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << python << " with torch is not available";
  }
  ModelRecord m;
  m.hyper.feature = 24;
  m.hyper.hidden = 16;
  m.hyper.history = 3;
  m.norm.std.fill(1.0);
  m.weights = InitParams(NetShape::From(m.hyper), 5);
  const SafetensorsFile golden_io = ReadSafetensors(kData + "golden_io.safetensors");
  const SafeTensor& frames4 = *golden_io.Find("frames");
  SafeTensor frames = frames4;  // keep 3 of the 4 steps per window
  frames.shape[1] = 3;
  frames.bytes.clear();
  for (int w = 0; w < 2; ++w)
    frames.bytes.insert(frames.bytes.end(), frames4.bytes.begin() + (w * 4) * kFrameBytes,
                        frames4.bytes.begin() + (w * 4 + 3) * kFrameBytes);
  const std::vector<float> out = RunWindows(m, frames);  // [6, 2]
  std::vector<float> rows(12);
  for (int w = 0; w < 2; ++w)
    for (int j = 0; j < 6; ++j) rows[w * 6 + j] = out[w * 6 + j];
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("bc_nn_golden_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ExportSafetensors(m, (dir / "model.safetensors").string());
  SafetensorsFile io;
  io.tensors.emplace_back("frames", frames);
  io.tensors.emplace_back("output", F32Tensor({2, 6}, rows.data()));
  WriteSafetensors((dir / "io.safetensors").string(), io);
  const std::string cmd = std::string(python) + " " + bc::testing::TestDataDir() +
                          "/../../tools/make_golden.py check " +
                          (dir / "model.safetensors").string() + " " +
                          (dir / "io.safetensors").string() + " >" + (dir / "out.txt").string();
  const int rc = std::system(cmd.c_str());
  std::FILE* f = std::fopen((dir / "out.txt").c_str(), "r");
  char line[4096] = {0};
  if (f != nullptr) {
    if (std::fgets(line, sizeof line, f) == nullptr) line[0] = 0;
    std::fclose(f);
  }
  std::filesystem::remove_all(dir);
  EXPECT_EQ(rc, 0) << line;
  EXPECT_NE(std::string(line).find("max_abs_diff"), std::string::npos) << line;
}

}  // namespace
}  // namespace bc::nn
