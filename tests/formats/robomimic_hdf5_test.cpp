// formats/robomimic_hdf5: the writer's file read back with the HDF5 library
// itself, and the reader on files written by hand as another tool would.
#include "formats/robomimic_hdf5.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <filesystem>
#include <tuple>

#include "tests/formats/hdf5_handmade.hpp"
#include "tests/test_paths.hpp"

namespace bc::formats {
namespace {

using testing::DimsOf;
using testing::DtypeOf;
using testing::H5;

class RobomimicHdf5 : public ::testing::Test {
 protected:
  void SetUp() override {
    SilenceHdf5Errors();
    dir_ = std::filesystem::temp_directory_path() /
           ("bc-robomimic-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::filesystem::path dir_;
};

RobomimicDemo MakeDemo(const std::string& name, int t, bool success) {
  RobomimicDemo d;
  d.name = name;
  for (int i = 0; i < t; ++i) {
    Frame f;
    for (int p = 0; p < kFrameBytes; ++p) f.rgb[p] = static_cast<std::uint8_t>(p * 3 + i * 11);
    d.frames.push_back(f);
    Joints j;
    for (int k = 0; k < kJointCount; ++k) j[k] = 0.1 * i + 0.01 * k;
    d.joints.push_back(j);
    d.actions.push_back(Joints{0.5, -0.5, 0.0, 0.0, 0.0, 0.25});
  }
  d.success = success;
  d.attrs = {{"seed", 18446744073709551615ull}, {"bench", "bench:1"}, {"placement_offset", -1.0}};
  return d;
}

TEST_F(RobomimicHdf5, WriterFileReadBackByTheHdf5LibraryHasRobomimicsLayout) {
  const std::string path = Path("w.hdf5");
  {
    RobomimicWriter w(path, {{"env_args", R"({"env_name":"x"})"}, {"action_rep", "delta"}});
    w.Add(MakeDemo("demo_0", 3, true));
    w.Add(MakeDemo("demo_1", 1, false));
    w.Finish({{"train", {"demo_0"}}, {"left", {"demo_0", "demo_1"}}, {"empty", {}}});
  }
  H5 f(testing::OpenH5(path), H5Fclose);
  ASSERT_GE(f.id, 0);
  EXPECT_EQ(testing::NumberAttrOf<std::int64_t>(f, "data", "total", H5T_NATIVE_INT64), 4);
  EXPECT_EQ(testing::StringAttrOf(f, "data", "env_args"), R"({"env_name":"x"})");
  EXPECT_EQ(testing::StringAttrOf(f, "data", "action_rep"), "delta");
  EXPECT_EQ(testing::NumberAttrOf<std::uint64_t>(f, "data/demo_0", "seed", H5T_NATIVE_UINT64),
            18446744073709551615ull);
  EXPECT_EQ(testing::NumberAttrOf<std::int64_t>(f, "data/demo_0", "num_samples", H5T_NATIVE_INT64),
            3);
  EXPECT_EQ(DimsOf(f, "data/demo_0/obs/wrist_rgb"), (std::vector<hsize_t>{3, 64, 64, 3}));
  EXPECT_EQ(DtypeOf(f, "data/demo_0/obs/wrist_rgb"), "uint8");
  EXPECT_EQ(DimsOf(f, "data/demo_0/obs/joint_pos"), (std::vector<hsize_t>{3, 6}));
  EXPECT_EQ(DtypeOf(f, "data/demo_0/obs/joint_pos"), "float64");
  EXPECT_EQ(DtypeOf(f, "data/demo_0/actions"), "float64");
  EXPECT_EQ(DtypeOf(f, "data/demo_0/rewards"), "float64");
  EXPECT_EQ(DtypeOf(f, "data/demo_0/dones"), "int64");
  // Frames chunked one step each, shuffled then gzipped.
  {
    H5 ds(H5Dopen2(f, "data/demo_0/next_obs/wrist_rgb", H5P_DEFAULT), H5Dclose);
    H5 dcpl(H5Dget_create_plist(ds), H5Pclose);
    ASSERT_EQ(H5Pget_layout(dcpl), H5D_CHUNKED);
    hsize_t chunk[4] = {};
    ASSERT_EQ(H5Pget_chunk(dcpl, 4, chunk), 4);
    EXPECT_EQ((std::vector<hsize_t>(chunk, chunk + 4)), (std::vector<hsize_t>{1, 64, 64, 3}));
    ASSERT_EQ(H5Pget_nfilters(dcpl), 2);
    unsigned flags = 0;
    std::size_t n = 0;
    EXPECT_EQ(H5Pget_filter2(dcpl, 0, &flags, &n, nullptr, 0, nullptr, nullptr),
              H5Z_FILTER_SHUFFLE);
    n = 0;  // no cd_values buffer
    EXPECT_EQ(H5Pget_filter2(dcpl, 1, &flags, &n, nullptr, 0, nullptr, nullptr),
              H5Z_FILTER_DEFLATE);
  }
  const RobomimicDemo d0 = MakeDemo("demo_0", 3, true);
  const auto obs = testing::ReadAll<std::uint8_t>(f, "data/demo_0/obs/wrist_rgb", H5T_NATIVE_UINT8);
  const auto next =
      testing::ReadAll<std::uint8_t>(f, "data/demo_0/next_obs/wrist_rgb", H5T_NATIVE_UINT8);
  ASSERT_EQ(obs.size(), 3u * kFrameBytes);
  ASSERT_EQ(next.size(), 3u * kFrameBytes);
  for (int t = 0; t < 3; ++t) {
    EXPECT_TRUE(std::equal(d0.frames[t].rgb.begin(), d0.frames[t].rgb.end(),
                           obs.begin() + t * kFrameBytes));
    const int n = std::min(t + 1, 2);  // the last repeats the final frame
    EXPECT_TRUE(std::equal(d0.frames[n].rgb.begin(), d0.frames[n].rgb.end(),
                           next.begin() + t * kFrameBytes));
  }
  const auto next_j =
      testing::ReadAll<double>(f, "data/demo_0/next_obs/joint_pos", H5T_NATIVE_DOUBLE);
  EXPECT_DOUBLE_EQ(next_j[0 * 6 + 2], d0.joints[1][2]);
  EXPECT_DOUBLE_EQ(next_j[2 * 6 + 2], d0.joints[2][2]);
  EXPECT_EQ(testing::ReadAll<double>(f, "data/demo_0/rewards", H5T_NATIVE_DOUBLE),
            (std::vector<double>{0, 0, 1}));
  EXPECT_EQ(testing::ReadAll<double>(f, "data/demo_1/rewards", H5T_NATIVE_DOUBLE),
            (std::vector<double>{0}));
  EXPECT_EQ(testing::ReadAll<std::int64_t>(f, "data/demo_0/dones", H5T_NATIVE_INT64),
            (std::vector<std::int64_t>{0, 0, 1}));
  EXPECT_EQ(testing::NamesOf(f, "mask/left"), (std::vector<std::string>{"demo_0", "demo_1"}));
  EXPECT_EQ(DtypeOf(f, "mask/left"), "|S6");
  EXPECT_TRUE(testing::NamesOf(f, "mask/empty").empty());
}

TEST_F(RobomimicHdf5, ReaderTakesAHandMadeFileIgnoringExtraKeys) {
  const std::string path = Path("hand.hdf5");
  testing::WriteHandMadeFile(path, {3, 5});
  RobomimicReader r(path);
  const RobomimicSummary& s = r.summary();
  EXPECT_EQ(s.total, 8);
  EXPECT_EQ(s.demos, (std::vector<std::string>{"demo_0", "demo_1"}));
  EXPECT_EQ(s.masks.at("train"), (std::vector<std::string>{"demo_0"}));
  EXPECT_EQ(s.masks.at("valid"), (std::vector<std::string>{"demo_1"}));
  const DemoLayout layout = r.Check("demo_1");
  EXPECT_EQ(layout.image_key, "agentview_image");
  EXPECT_EQ(layout.joint_key, "robot0_joint_pos");
  EXPECT_EQ(layout.samples, 5);
  const RobomimicDemo d = r.Read("demo_1", layout);
  ASSERT_EQ(d.frames.size(), 5u);
  EXPECT_EQ(d.frames[2].rgb[5], static_cast<std::uint8_t>(2 * 7 + 2 * kFrameBytes + 5));
  EXPECT_DOUBLE_EQ(d.joints[4][3], 4.0 / 64 + 3.0 / 16);  // float32 widened exactly
  EXPECT_TRUE(d.success);
}

TEST_F(RobomimicHdf5, RefusesAWrongImageShapeAndAWrongActionWidthWithTheReason) {
  {
    const std::string path = Path("big.hdf5");
    {
      H5 f(testing::CreateH5(path), H5Fclose);
      testing::PutDemo(f, "demo_3", 2, 84, 6, "wrist_rgb", "joint_pos");
    }
    RobomimicReader r(path);
    try {
      r.Check("demo_3");
      FAIL() << "accepted an 84x84 image";
    } catch (const FormatError& e) {
      EXPECT_EQ(std::string(e.what()), path + ": demo_3/obs/wrist_rgb is 84x84x3, need 64x64x3");
    }
  }
  const std::string path = Path("wide.hdf5");
  {
    H5 f(testing::CreateH5(path), H5Fclose);
    testing::PutDemo(f, "demo_0", 2, 64, 7);
  }
  RobomimicReader r(path);
  try {
    r.Check("demo_0");
    FAIL() << "accepted 7-wide actions";
  } catch (const FormatError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": demo_0/actions is 7 wide, need 6 (one per joint)");
  }
}

TEST_F(RobomimicHdf5, RefusesFilesThatAreNotRobomimicDatasets) {
  const auto message = [](const std::string& p) {
    try {
      RobomimicReader r(p);
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message(Path("none.hdf5")), Path("none.hdf5") + ": no such file");
  {
    std::FILE* f = std::fopen(Path("text.hdf5").c_str(), "w");
    std::fputs("not hdf5\n", f);
    std::fclose(f);
  }
  EXPECT_EQ(message(Path("text.hdf5")),
            Path("text.hdf5") + ": not an HDF5 file, or it cannot be read");
  { H5 f(testing::CreateH5(Path("empty.hdf5")), H5Fclose); }
  EXPECT_EQ(message(Path("empty.hdf5")),
            Path("empty.hdf5") + ": no group /data (not a robomimic dataset)");
  {
    H5 f(testing::CreateH5(Path("nodemos.hdf5")), H5Fclose);
    testing::PutGroup(f, "data/other");
  }
  EXPECT_EQ(message(Path("nodemos.hdf5")), Path("nodemos.hdf5") + ": /data holds no demo_N groups");
}

/// The FormatError a call throws, or "accepted".
template <typename F>
std::string Refusal(F&& f) {
  try {
    f();
  } catch (const FormatError& e) {
    return e.what();
  }
  return "accepted";
}

// A 5 KB file may declare a million-step demo: it is refused for what it
// declares (the cap) before a frame is allocated, not read as 12 GB.
TEST_F(RobomimicHdf5, RefusesADemoDeclaringMoreStepsThanTheCap) {
  const std::string path = Path("million.hdf5");
  {
    H5 f(testing::CreateH5(path), H5Fclose);
    const hsize_t t = 1000000;
    testing::PutUnwritten(f, "data/demo_0/obs/wrist_rgb", H5T_STD_U8LE, {t, 64, 64, 3},
                          {1, 64, 64, 3});
    testing::PutUnwritten(f, "data/demo_0/obs/joint_pos", H5T_IEEE_F64LE, {t, 6}, {1024, 6});
    testing::PutUnwritten(f, "data/demo_0/actions", H5T_IEEE_F64LE, {t, 6}, {1024, 6});
  }
  ASSERT_LT(std::filesystem::file_size(path), 20000u);
  EXPECT_EQ(Refusal([&] { RobomimicReader r(path); }),
            path + ": demo_0 has more than 10000 samples, need 0..10000");
}

// Chunks never written read as fill values: 149 black frames of 150 are
// not frames. Likewise joints whose contiguous storage was never allocated.
TEST_F(RobomimicHdf5, RefusesADemoWhoseChunksWereNeverWritten) {
  const std::string path = Path("holes.hdf5");
  {
    H5 f(testing::CreateH5(path), H5Fclose);
    testing::PutDemo(f, "demo_0", 150, 64, 6, "wrist_rgb", "joint_pos");
    H5Ldelete(f, "data/demo_0/obs/wrist_rgb", H5P_DEFAULT);
    testing::PutUnwritten(f, "data/demo_0/obs/wrist_rgb", H5T_STD_U8LE, {150, 64, 64, 3},
                          {1, 64, 64, 3}, 1);
    testing::PutDemo(f, "demo_1", 3, 64, 6, "wrist_rgb", "joint_pos");
    H5Ldelete(f, "data/demo_1/obs/joint_pos", H5P_DEFAULT);
    testing::PutUnwritten(f, "data/demo_1/obs/joint_pos", H5T_IEEE_F64LE, {3, 6});
  }
  RobomimicReader r(path);
  EXPECT_EQ(Refusal([&] { r.Check("demo_0"); }),
            path +
                ": demo_0/obs/wrist_rgb declares 150 steps but 149 of its 150 chunks were "
                "never written");
  EXPECT_EQ(Refusal([&] { r.Check("demo_1"); }),
            path +
                ": demo_1/obs/joint_pos declares 144 bytes but the file holds 0 of them "
                "(never written)");
}

// A filter key's names are bounded in count and length before any is read
// (100,000 names of 100,000 bytes would be 10 GB).
TEST_F(RobomimicHdf5, RefusesFilterKeysOverTheCaps) {
  for (const auto& [count, width, want] :
       {std::tuple{hsize_t{100000}, std::size_t{100000}, "lists 100000 names, at most 10000"},
        std::tuple{hsize_t{2}, std::size_t{100000},
                   "holds names of 100000 bytes, at most 255 each"}}) {
    const std::string path = Path("mask.hdf5");
    {
      H5 f(testing::CreateH5(path), H5Fclose);
      testing::PutDemo(f, "demo_0", 2);
      H5 type(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(type, width);
      testing::PutUnwritten(f, "mask/train", type, {count});
    }
    EXPECT_EQ(Refusal([&] { RobomimicReader r(path); }), path + ": mask/train " + want);
  }
}

// `dataset info` streams every demo's actions; a shape the file cannot
// hold is refused, not allocated (13 GB) or printed as "inf".
TEST_F(RobomimicHdf5, ActionRangeRefusesActionsOverTheCaps) {
  for (const auto& [dims, chunk, want] :
       {std::tuple{std::vector<hsize_t>{hsize_t{1} << 28, 6}, std::vector<hsize_t>{1024, 6},
                   "demo_0/actions has 268435456 steps, at most 10000"},
        std::tuple{std::vector<hsize_t>{hsize_t{1} << 32, hsize_t{1} << 32},
                   std::vector<hsize_t>{1, 1024},
                   "demo_0/actions has 4294967296 steps, at most 10000"},
        std::tuple{std::vector<hsize_t>{4, 6}, std::vector<hsize_t>{1, 6},
                   "demo_0/actions declares 4 steps but 4 of its 4 chunks were never written"}}) {
    const std::string path = Path("actions.hdf5");
    {
      H5 f(testing::CreateH5(path), H5Fclose);
      testing::PutDemo(f, "demo_0", 2);  // num_samples 2
      H5Ldelete(f, "data/demo_0/actions", H5P_DEFAULT);
      testing::PutUnwritten(f, "data/demo_0/actions", H5T_IEEE_F64LE, dims, chunk);
    }
    RobomimicReader r(path);
    EXPECT_EQ(Refusal([&] { (void)r.ActionRange(); }), path + ": " + want);
  }
}

// A gzip chunk that would inflate past its size (8 KB to 8 MB) is
// refused before HDF5, which would inflate all of it, reads it.
TEST_F(RobomimicHdf5, RefusesAGzipChunkThatInflatesPastTheCap) {
  const std::string path = Path("bomb.hdf5");
  {
    H5 f(testing::CreateH5(path), H5Fclose);
    testing::PutDemo(f, "demo_0", 2, 64, 6, "wrist_rgb", "joint_pos");
    H5Ldelete(f, "data/demo_0/obs/wrist_rgb", H5P_DEFAULT);
    H5 dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    const hsize_t chunk[4] = {1, 64, 64, 3}, dims[4] = {2, 64, 64, 3};
    H5Pset_chunk(dcpl, 4, chunk);
    H5Pset_deflate(dcpl, 1);
    H5 space(H5Screate_simple(4, dims, nullptr), H5Sclose);
    H5 ds(H5Dcreate2(f, "data/demo_0/obs/wrist_rgb", H5T_STD_U8LE, space, H5P_DEFAULT, dcpl,
                     H5P_DEFAULT),
          H5Dclose);
    std::vector<std::uint8_t> zeros(8u << 20, 0);
    uLongf size = compressBound(static_cast<uLong>(zeros.size()));
    std::vector<std::uint8_t> bomb(size);
    ASSERT_EQ(compress2(bomb.data(), &size, zeros.data(), zeros.size(), 9), Z_OK);
    ASSERT_LT(size, 12288u);  // stored smaller than a frame
    for (hsize_t t = 0; t < 2; ++t) {
      const hsize_t at[4] = {t, 0, 0, 0};
      ASSERT_GE(H5Dwrite_chunk(ds, H5P_DEFAULT, 0, at, size, bomb.data()), 0);
    }
  }
  RobomimicReader r(path);
  EXPECT_EQ(Refusal([&] { r.Check("demo_0"); }),
            path +
                ": demo_0/obs/wrist_rgb holds a gzip chunk that does not inflate to 12288 "
                "bytes (damaged, or a decompression bomb)");
}

// A FIFO is refused at once (it would block HDF5's open forever).
TEST_F(RobomimicHdf5, RefusesAFifoWithoutWaitingOnIt) {
  const std::string path = Path("pipe.hdf5");
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  EXPECT_EQ(Refusal([&] { RobomimicReader r(path); }), path + ": a FIFO, not a regular file");
}

// A damaged global heap on which HDF5 1.10's H5HG_read loops for ever (found
// by fuzz_import; it hung `dataset info` and the fuzzer) is refused when the
// reader's probe runs out of time, and the parent never reads it.
TEST_F(RobomimicHdf5, RefusesAFileOnWhichHdf5LoopsWhenTheProbeRunsOutOfTime) {
  const std::string path =
      std::string(bc::testing::TestDataDir()) + "/fuzz/import/hdf5-loops-in-global-heap-read";
  SetProbeLimit(std::chrono::milliseconds(300));
  const std::string why = Refusal([&] { RobomimicReader r(path); });
  SetProbeLimit(kDefaultProbeLimit);
  EXPECT_EQ(why, path +
                     ": HDF5 did not finish reading its metadata in 300 ms (a damaged file); "
                     "refused");
}

}  // namespace
}  // namespace bc::formats
