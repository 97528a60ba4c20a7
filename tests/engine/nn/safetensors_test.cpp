#include "engine/nn/safetensors.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "engine/nn/network.hpp"

namespace bc::nn {
namespace {

class NnSafetensors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("bc_nn_st_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  void WriteRaw(const std::string& name, const std::string& header, std::size_t data_bytes,
                std::uint64_t declared = 0) const {
    std::ofstream out(Path(name), std::ios::binary);
    const std::uint64_t n = declared ? declared : header.size();
    for (int i = 0; i < 8; ++i) out.put(static_cast<char>((n >> (8 * i)) & 0xFF));
    out << header << std::string(data_bytes, '\0');
  }
  ModelRecord SmallModel() const {
    ModelRecord m;
    m.rep = ActionRep::kPosition;
    m.hyper.feature = 8;
    m.hyper.hidden = 6;
    m.hyper.history = 7;
    m.hyper.lr = 3e-4;
    m.hyper.seed = 42;
    m.norm.mean = {0.1, -0.2, 0.3, 1e-9, 0, 2.5};
    m.norm.std = {0.01, 0.02, 0.03, 0.001, 1, 0.5};
    m.weights = InitParams(NetShape::From(m.hyper), 9);
    return m;
  }
  std::filesystem::path dir_;
};

TEST_F(NnSafetensors, ModelRoundTripsWeightsHyperParamsAndNormalisation) {
  const ModelRecord m = SmallModel();
  ExportSafetensors(m, Path("m.safetensors"));
  const ModelRecord r = ImportSafetensors(Path("m.safetensors"));
  EXPECT_EQ(r.weights, m.weights);
  EXPECT_EQ(r.hyper, m.hyper);
  EXPECT_EQ(r.norm, m.norm);
  EXPECT_EQ(r.rep, ActionRep::kPosition);
  const SafetensorsFile f = ReadSafetensors(Path("m.safetensors"));
  ASSERT_NE(f.Find("lstm.weight_ih_l0"), nullptr);
  EXPECT_EQ(f.Find("lstm.weight_ih_l0")->shape, (std::vector<std::int64_t>{24, 8}));
  EXPECT_EQ(f.metadata.at("format"), "pt");
}

TEST_F(NnSafetensors, RejectsMalformedFilesWithClearErrors) {
  auto expect_error = [&](const std::string& name, const std::string& fragment) {
    try {
      ImportSafetensors(Path(name));
      ADD_FAILURE() << name << " was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  { std::ofstream(Path("short")) << "abc"; }
  expect_error("short", "shorter than the 8-byte");
  WriteRaw("len", "{}", 0, 1000);
  expect_error("len", "header length 1000 exceeds");
  WriteRaw("json", "{\"a\": [1, 2,]}", 0);
  expect_error("json", "JSON");
  WriteRaw("trunc", R"({"x":{"dtype":"F32","shape":[4],"data_offsets":[0,16]}})", 8);
  expect_error("trunc", "truncated");
  WriteRaw("fit", R"({"x":{"dtype":"F32","shape":[3],"data_offsets":[0,16]}})", 16);
  expect_error("fit", "do not fit its shape");
  WriteRaw("missing", R"({"x":{"dtype":"F32","shape":[4],"data_offsets":[0,16]}})", 16);
  expect_error("missing", "missing tensor \"encoder.0.weight\"");

  // A wrong shape in an otherwise valid model file.
  const ModelRecord m = SmallModel();
  ExportSafetensors(m, Path("good"));
  SafetensorsFile f = ReadSafetensors(Path("good"));
  for (auto& [name, t] : f.tensors)
    if (name == "head.bias") t = F32Tensor({5}, m.weights.data());
  WriteSafetensors(Path("shape"), f);
  expect_error("shape", "tensor \"head.bias\" is F32 [5], expected F32 [6]");
}

TEST_F(NnSafetensors, TorchStateDictWithoutMetadataImportsAsIdentityDeltaModel) {
  ModelRecord m = SmallModel();
  ExportSafetensors(m, Path("m"));
  SafetensorsFile f = ReadSafetensors(Path("m"));
  f.metadata.clear();
  WriteSafetensors(Path("plain"), f);
  const ModelRecord r = ImportSafetensors(Path("plain"));
  EXPECT_EQ(r.weights, m.weights);
  EXPECT_EQ(r.rep, ActionRep::kDelta);
  EXPECT_EQ(r.norm.std[0], 1.0);
  EXPECT_FALSE(r.notes.empty());
}

}  // namespace
}  // namespace bc::nn
