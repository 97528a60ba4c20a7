// A byte flipped inside a stored frame (demo or trial step) is caught by
// loading and by Check(), which integrity_check alone does not see.
#include "db/frame_checksum.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "db/schema.hpp"
#include "db/store.hpp"
#include "tests/db/store_fixture.hpp"
#include "tests/test_paths.hpp"

namespace bc::db {
namespace {

/// Flips one bit of byte `byte` of the blob `column` in the row `where`.
void FlipByte(const std::string& path, const std::string& table, const std::string& column,
              const std::string& where, int byte) {
  Connection raw(path, false);
  std::vector<std::uint8_t> blob;
  {
    Statement st(raw, "SELECT " + column + " FROM " + table + " WHERE " + where);
    ASSERT_TRUE(st.Step());
    const auto bytes = st.Blob(0);
    blob.assign(bytes.begin(), bytes.end());
  }
  ASSERT_GT(blob.size(), static_cast<std::size_t>(byte));
  blob[static_cast<std::size_t>(byte)] ^= 0x10;
  Statement up(raw, "UPDATE " + table + " SET " + column + " = ? WHERE " + where);
  up.Add(std::span<const std::uint8_t>(blob)).Run();
}

std::string LoadError(const std::function<void()>& load) {
  try {
    load();
  } catch (const StoreError& e) {
    return e.what();
  }
  return "";
}

std::string DbCheckOutput(const std::string& path, int& code) {
  const std::string command = std::string(bc::testing::BinaryPath()) + " db check --db " + path + " 2>&1";
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = pclose(pipe);
  code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

TEST_F(StoreTest, FlippedDemoFrameByteFailsLoadAndCheck) {
  const std::string path = PathIn("s.db");
  std::int64_t demo = 0;
  {
    Store store(path);
    for (int d = 0; d < 3; ++d) {
      auto writer = store.BeginDemo(SampleDemo());
      for (int i = 0; i < 20; ++i) ASSERT_TRUE(writer->Append(SampleFrame(i)).ok());
      demo = writer->id();
    }
    EXPECT_TRUE(store.Check().healthy);
  }
  ASSERT_EQ(demo, 3);
  FlipByte(path, "frames", "rgb", "demo_id = 3 AND idx = 17", 5000);
  Store store(path);
  EXPECT_EQ(LoadError([&] { store.LoadFrames(demo); }),
            path + ": demo 3 frame 17: checksum mismatch");
  EXPECT_EQ(store.LoadFrames(2).size(), 20u);  // the other demos still load
  const CheckReport report = store.Check();
  EXPECT_EQ(report.integrity, "ok");  // SQLite's own check does not see it
  EXPECT_FALSE(report.healthy);
  ASSERT_EQ(report.problems.size(), 1u);
  EXPECT_EQ(report.problems[0], "demo 3 frame 17: checksum mismatch");
  int code = 0;
  const std::string out = DbCheckOutput(path, code);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("problem: demo 3 frame 17: checksum mismatch"), std::string::npos) << out;
}

TEST_F(StoreTest, FlippedTrialStepFrameByteFailsLoadAndCheck) {
  const std::string path = PathIn("s.db");
  std::int64_t trial = 0;
  {
    Store store(path);
    TrialInfo info;
    info.model_id = store.InsertModel(ModelRecord{});
    auto writer = store.BeginTrial(info);
    for (int i = 0; i < 5; ++i) {
      TrialStep s;
      s.index = i;
      if (i != 2) s.frame = SampleFrame(i).frame;  // a step without a frame has no checksum
      ASSERT_TRUE(writer->AppendStep(s).ok());
    }
    trial = writer->id();
    EXPECT_TRUE(store.Check().healthy);
  }
  FlipByte(path, "trial_steps", "frame", "trial_id = 1 AND idx = 3", 12287);
  Store store(path);
  EXPECT_EQ(LoadError([&] { store.LoadTrialSteps(trial); }),
            path + ": trial 1 step 3: checksum mismatch");
  const CheckReport report = store.Check();
  EXPECT_FALSE(report.healthy);
  ASSERT_EQ(report.problems.size(), 1u);
  EXPECT_EQ(report.problems[0], "trial 1 step 3: checksum mismatch");
}

// Values from the reference implementation (libxxhash XXH64(data, size, 0)).
TEST(FrameChecksum, MatchesReferenceXxh64) {
  const auto of = [](const std::vector<std::uint8_t>& v) { return FrameChecksum(v); };
  EXPECT_EQ(of({}), 0xef46db3751d8e999ull);
  EXPECT_EQ(of({'a', 'b', 'c'}), 0x44bc2cf5ad770999ull);
  std::vector<std::uint8_t> b37(37);
  for (int i = 0; i < 37; ++i) b37[i] = static_cast<std::uint8_t>(i);
  EXPECT_EQ(of(b37), 0xd93fa2dfee5c24c9ull);  // stripes, words, a 4-byte and single bytes
  std::vector<std::uint8_t> frame(kFrameBytes);
  for (int p = 0; p < kFrameBytes; ++p) frame[p] = static_cast<std::uint8_t>(p * 7 + 3);
  EXPECT_EQ(of(frame), 0x2ec9210f72e7f712ull);
}

TEST_F(StoreTest, SchemaOneFramesMigrateUnverifiedAndStillLoad) {
  const std::string path = PathIn("v1.db");
  {
    Connection raw(path, true);
    MakeOlderStore(raw, 1);
    raw.Exec(
        "INSERT INTO demos (id, placement, operator_name, driver, started_ms, ended_ms, status,"
        " late_ticks, seed, config, fault, notes, writer_pid) VALUES (1, 'left', 'ada', 'sim',"
        " 0, 0, 'complete', 0, 0, '', '', '', 0)");
    Statement st(raw,
                 "INSERT INTO frames (demo_id, idx, t_ms, buttons, rgb) VALUES (1, ?, 0, 0, ?)");
    for (int i = 0; i < 3; ++i) {
      st.Reset();
      const FrameRecord f = SampleFrame(i);
      st.AddAll(i, std::span<const std::uint8_t>(f.frame.rgb.data(), f.frame.rgb.size())).Run();
    }
  }
  Store store(path);  // migrates to the current schema
  EXPECT_EQ(store.LoadFrames(1).size(), 3u);
  const CheckReport report = store.Check();
  EXPECT_TRUE(report.healthy);
  EXPECT_EQ(report.unverified_frames, 3);
  // Frames appended after the migration carry their checksum.
  auto writer = store.BeginDemo(SampleDemo());
  ASSERT_TRUE(writer->Append(SampleFrame(0)).ok());
  EXPECT_EQ(store.Check().unverified_frames, 3);
}

}  // namespace
}  // namespace bc::db
