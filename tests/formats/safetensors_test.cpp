#include "formats/safetensors.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "engine/nn/network.hpp"
#include "formats/model_file.hpp"
#include "tests/formats/crafted_models.hpp"
#include "tests/test_paths.hpp"

namespace bc::formats {
namespace {

using testing::SmallModel;

class Safetensors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("bc_formats_st_" + std::to_string(::getpid()));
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
  std::filesystem::path dir_;
};

TEST_F(Safetensors, ModelRoundTripsWeightsHyperParamsAndNormalisation) {
  const ModelRecord m = SmallModel();
  ExportSafetensors(m, Path("m.safetensors"));
  const ModelRecord r = ImportSafetensors(Path("m.safetensors"));
  EXPECT_EQ(r.weights, m.weights);
  EXPECT_EQ(r.hyper, m.hyper);
  EXPECT_EQ(r.norm, m.norm);
  EXPECT_EQ(r.rep, ActionRep::kPosition);
  EXPECT_TRUE(r.notes.empty()) << r.notes;
  const SafetensorsFile f = ReadSafetensors(Path("m.safetensors"));
  ASSERT_NE(f.Find("lstm.weight_ih_l0"), nullptr);
  EXPECT_EQ(f.Find("lstm.weight_ih_l0")->shape, (std::vector<std::int64_t>{24, 8}));
  EXPECT_EQ(f.Find("lstm.weight_ih_l0")->dtype, "F32");
  EXPECT_EQ(f.metadata.at("format"), "pt");
  EXPECT_EQ(f.tensors.front().first, "encoder.0.weight");  // data order is state_dict order
}

// torch loads what the station writes if names, dtypes, shapes and bytes are
// PyTorch's: a file PyTorch wrote comes back out identical in all four.
TEST_F(Safetensors, ReExportOfAPyTorchFileKeepsItsNamesDtypesShapesAndBytes) {
  const std::string torch_file = std::string(bc::testing::TestDataDir()) + "/nn/golden_policy.safetensors";
  const SafetensorsFile torch = ReadSafetensors(torch_file);
  const std::vector<std::uint8_t> bytes = ModelFileBytes(ImportSafetensors(torch_file));
  const SafetensorsFile ours = ParseSafetensors(bytes);
  ASSERT_EQ(ours.tensors.size(), torch.tensors.size());
  for (const auto& [name, t] : torch.tensors) {
    const SafeTensor* o = ours.Find(name);
    ASSERT_NE(o, nullptr) << name;
    EXPECT_EQ(o->dtype, t.dtype) << name;
    EXPECT_EQ(o->shape, t.shape) << name;
    EXPECT_TRUE(o->bytes == t.bytes) << name;
  }
  for (const auto& [key, value] : torch.metadata) EXPECT_EQ(ours.metadata.at(key), value) << key;
}

TEST_F(Safetensors, FileRoundTripsTensorsOfBothDtypesAndEmptyOnes) {
  SafetensorsFile f;
  const float x[3] = {1.5f, -2.0f, 3.25f};
  f.tensors.emplace_back("x", F32Tensor({3}, x));
  f.tensors.emplace_back("empty", F32Tensor({0, 4}, nullptr));
  f.tensors.emplace_back("u8", SafeTensor{"U8", {2}, {7, 9}});
  f.metadata["k"] = "v \"quoted\"\n";
  WriteSafetensors(Path("f"), f);
  const SafetensorsFile r = ReadSafetensors(Path("f"));
  ASSERT_EQ(r.tensors.size(), 3u);
  EXPECT_EQ(r.Find("x")->Floats(), (std::vector<float>{1.5f, -2.0f, 3.25f}));
  EXPECT_TRUE(r.Find("empty")->Floats().empty());
  EXPECT_EQ(r.Find("empty")->shape, (std::vector<std::int64_t>{0, 4}));
  EXPECT_EQ(r.Find("u8")->bytes, (std::vector<std::uint8_t>{7, 9}));
  EXPECT_EQ(r.metadata.at("k"), "v \"quoted\"\n");
  // The header is padded so the data starts 8-byte aligned: 12 + 0 + 2 bytes of it.
  EXPECT_EQ((std::filesystem::file_size(Path("f")) - 14) % 8, 0u);
}

TEST_F(Safetensors, RejectsMalformedFilesWithClearErrors) {
  auto expect_error = [&](const std::string& name, const std::string& fragment) {
    try {
      ImportSafetensors(Path(name));
      ADD_FAILURE() << name << " was accepted";
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind(Path(name), 0), 0u) << e.what();
    }
  };
  { std::ofstream(Path("short")) << "abc"; }
  expect_error("short", "shorter than the 8-byte");
  WriteRaw("len", "{}", 0, 1000);
  expect_error("len", "header length 1000 exceeds");
  WriteRaw("json", "{\"a\": [1, 2,]}", 0);
  expect_error("json", "JSON");
  WriteRaw("trunc", R"({"x":{"dtype":"F32","shape":[4],"data_offsets":[0,16]}})", 8);
  expect_error("trunc", "needs more bytes than the data section has (8)");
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

TEST_F(Safetensors, TorchStateDictWithoutMetadataNeedsRepHistoryAndNormalisationSaid) {
  const ModelRecord m = SmallModel();
  ExportSafetensors(m, Path("m"));
  SafetensorsFile f = ReadSafetensors(Path("m"));
  f.metadata = {{"format", "pt"}};  // what torch's save_file writes
  WriteSafetensors(Path("plain"), f);
  EXPECT_THROW(ImportSafetensors(Path("plain")), FormatError);
  ImportOptions o;
  o.rep = ActionRep::kDelta;
  EXPECT_THROW(ImportSafetensors(Path("plain"), o), FormatError);  // no H
  o.history = 5;
  EXPECT_THROW(ImportSafetensors(Path("plain"), o), FormatError);  // no normalisation
  o.norm = Normalisation{};
  o.norm->std.fill(1.0);
  const ModelRecord r = ImportSafetensors(Path("plain"), o);
  EXPECT_EQ(r.weights, m.weights);
  EXPECT_EQ(r.rep, ActionRep::kDelta);
  EXPECT_EQ(r.hyper.history, 5);
  EXPECT_EQ(r.norm, *o.norm);
  EXPECT_NE(r.notes.find("lr, batch, epochs, seed (unknown"), std::string::npos) << r.notes;
  // What the file records is not overridden.
  ImportOptions override_rep;
  override_rep.rep = ActionRep::kDelta;
  try {
    ImportSafetensors(Path("m"), override_rep);
    ADD_FAILURE() << "--rep overrode bc.rep";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("the file records bc.rep"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bc::formats
