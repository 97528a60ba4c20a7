// Hostile model files (issue 10): each is refused with one line naming the
// problem, before anything sized by the file is allocated.
#include "formats/model_file.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "tests/formats/crafted_models.hpp"

namespace bc::formats {
namespace {

using testing::CraftedCases;
using testing::Good;
using testing::Join;
using testing::SmallModel;

// The refusal's text, or "" when the bytes were accepted.
std::string Refusal(const std::vector<std::uint8_t>& bytes, const ImportOptions& o = {}) {
  try {
    ReadModelFile(bytes, o);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(ModelFile, TheUnmodifiedBaseFileImports) {
  EXPECT_EQ(Refusal(Join(Good())), "");
  const ModelRecord r = ReadModelFile(Join(Good()));
  EXPECT_EQ(r.weights, SmallModel().weights);
}

TEST(ModelFile, EveryCraftedFileIsRefusedWithOneLineNamingTheProblem) {
  for (const auto& c : CraftedCases()) {
    const std::string why = Refusal(c.bytes());
    EXPECT_NE(why, "") << c.name << " was accepted";
    EXPECT_NE(why.find(c.says), std::string::npos) << c.name << ": " << why;
    EXPECT_EQ(why.find('\n'), std::string::npos) << c.name << ": " << why;
  }
}

TEST(ModelFile, EveryPrefixOfAGoodFileIsRefused) {
  const std::vector<std::uint8_t> good = Join(Good());
  for (std::size_t n = 0; n < good.size(); n += n < 4096 ? 1 : 4093) {
    const std::vector<std::uint8_t> prefix(good.begin(), good.begin() + n);
    EXPECT_NE(Refusal(prefix), "") << n << " bytes accepted";
  }
}

TEST(ModelFile, NamesFromTheFileCannotBreakTheOneLine) {
  testing::Parts p = Good();
  p.header["__metadata__"]["bc.evil\nsecond line"] = "x";
  const std::string why = Refusal(Join(p));
  EXPECT_NE(why.find("unknown metadata \"bc.evil\\nsecond line\""), std::string::npos) << why;
  EXPECT_EQ(why.find('\n'), std::string::npos);
}

TEST(ModelFile, ExportRecordsTheEpochsActuallyRun) {
  ModelRecord m = SmallModel();
  m.hyper.epochs = 3;  // asked for
  m.curve.resize(11);  // run, to reach --min-steps
  const testing::Parts p = testing::Split(ModelFileBytes(m));
  EXPECT_EQ(p.header["__metadata__"]["bc.epochs"], "11");
  EXPECT_EQ(ReadModelFile(ModelFileBytes(m)).hyper.epochs, 11);
  m.curve.clear();  // no curve (an imported model): the stored count
  EXPECT_EQ(ReadModelFile(ModelFileBytes(m)).hyper.epochs, 3);
}

TEST(ModelFile, ExportRefusesWeightsThatDoNotMatchTheSizes) {
  ModelRecord m = SmallModel();
  m.weights.pop_back();
  EXPECT_THROW(ModelFileBytes(m), FormatError);
  m = SmallModel();
  m.hyper.hidden = 0;
  EXPECT_THROW(ModelFileBytes(m), FormatError);
}

class ModelFilePaths : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("bc_formats_mf_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string ImportRefusal(const std::string& path, const ImportOptions& o = {}) {
    try {
      ImportSafetensors(path, o);
    } catch (const FormatError& e) {
      return e.what();
    }
    return "";
  }
  std::filesystem::path dir_;
};

TEST_F(ModelFilePaths, OnlyRegularFilesAreRead) {
  EXPECT_EQ(ImportRefusal("/dev/zero"), "/dev/zero: a character device, not a regular file");
  EXPECT_EQ(ImportRefusal(dir_.string()), dir_.string() + ": a directory, not a regular file");
  ASSERT_EQ(::mkfifo(Path("fifo").c_str(), 0600), 0);
  // No writer: a blocking open would wait forever.
  EXPECT_EQ(ImportRefusal(Path("fifo")), Path("fifo") + ": a FIFO, not a regular file");
  EXPECT_NE(ImportRefusal(Path("absent")).find("cannot open"), std::string::npos);
}

TEST_F(ModelFilePaths, AFileOverTheCapIsRefusedBeforeReading) {
  { std::ofstream(Path("big")) << "x"; }
  std::filesystem::resize_file(Path("big"), kMaxFileBytes + 1);  // sparse: costs nothing
  EXPECT_EQ(ImportRefusal(Path("big")),
            Path("big") + ": 67108865 bytes, over the 67108864-byte cap");
}

TEST_F(ModelFilePaths, AHeaderLengthBeyondTheFileIsRefusedAfterEightBytes) {
  const auto bytes = Join("{}", {}, 4ull << 30);
  std::ofstream(Path("h"), std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  EXPECT_NE(ImportRefusal(Path("h")).find("header length 4294967296 exceeds the file (10 bytes)"),
            std::string::npos);
}

TEST_F(ModelFilePaths, NormalisationJsonIsCheckedLikeMetadata) {
  auto write = [&](const std::string& text) {
    std::ofstream(Path("norm.json")) << text;
    return Path("norm.json");
  };
  const Normalisation n = ReadNormalisationJson(
      write(R"({"mean": [0, 0.5, 0, 0, 0, -1], "std": [1, 1, 0.01, 1, 1, 2]})"));
  EXPECT_EQ(n.mean[1], 0.5);
  EXPECT_EQ(n.std[5], 2.0);
  for (const char* bad : {R"({"mean": [0,0,0,0,0,0], "std": [1,1,1,1,1,1e-300]})",
                          R"({"mean": [0,0,0,0,0], "std": [1,1,1,1,1,1]})",
                          R"({"mean": [0,0,0,0,0,0], "std": [1,1,1,1,1,1], "x": 1})",
                          R"({"mean": [0,0,0,0,0,0], "std": [1,1,1,1,1,"1"]})", "not json", "[]"}) {
    try {
      ReadNormalisationJson(write(bad));
      ADD_FAILURE() << bad << " accepted";
    } catch (const FormatError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(Path("norm.json") + ": ", 0), 0u) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ReadNormalisationJson("/dev/zero"), FormatError);
}

TEST(ModelFile, OptionsAreRangeCheckedToo) {
  testing::Parts p = Good();
  p.header.erase("__metadata__");
  const auto bytes = Join(p);
  ImportOptions o;
  o.rep = ActionRep::kPosition;
  o.history = 100000;
  o.norm = Normalisation{};
  o.norm->std.fill(1.0);
  EXPECT_NE(Refusal(bytes, o).find("--history = 100000 is outside 1..200"), std::string::npos);
  o.history = 20;
  o.norm->std[2] = 0;
  EXPECT_NE(Refusal(bytes, o).find("std of elbow = 0 is outside"), std::string::npos);
  o.norm->std[2] = 1;
  EXPECT_EQ(Refusal(bytes, o), "");
}

}  // namespace
}  // namespace bc::formats
