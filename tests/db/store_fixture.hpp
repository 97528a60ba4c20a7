#pragma once
// Shared by the store tests: a scratch directory per test and records with
// every field set to something other than its default.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "db/schema.hpp"
#include "db/store.hpp"

namespace bc::db {

/// Makes `raw`'s empty file a store of the older schema `version` (its
/// migrations 1..version, as that bcstation left them), for migration tests.
inline void MakeOlderStore(Connection& raw, int version) {
  raw.Exec("PRAGMA journal_mode = WAL");
  for (int v = 1; v <= version; ++v) raw.Exec(MigrationSql(v));
  raw.Exec("PRAGMA application_id = " + std::to_string(kApplicationId));
  raw.Exec("PRAGMA user_version = " + std::to_string(version));
}

class StoreTest : public ::testing::Test {
 public:
  /// A demo with every field set; seed above INT64_MAX.
  static DemoInfo SampleDemo();
  /// Frame `i`: distinct pixels, joints, velocities and buttons per index.
  static FrameRecord SampleFrame(int i);

 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/bc-db-test-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string PathIn(const std::string& name) const { return (dir_ / name).string(); }

  static std::string ReadBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

  std::filesystem::path dir_;
};

inline DemoInfo StoreTest::SampleDemo() {
  DemoInfo d;
  d.placement = "right";
  d.offset = 1.0;
  d.start_pose = {0.1, -0.2, 0.3, -0.4, 0.5, 0.0625};
  d.operator_name = "ada";
  d.driver = "sim";
  d.started_ms = 1714560000123;
  d.seed = 0xfedcba9876543210ull;  // above INT64_MAX: the sign bit must survive
  d.config = R"({"scene":"plant","noise":0.01})";
  d.notes = "first";
  return d;
}

inline FrameRecord StoreTest::SampleFrame(int i) {
  FrameRecord f;
  f.index = i;
  f.t_ms = i * 100 + 3;
  for (int p = 0; p < kFrameBytes; ++p) f.frame.rgb[p] = static_cast<std::uint8_t>(p * 7 + i);
  for (int j = 0; j < kJointCount; ++j) {
    f.joints[j] = 0.1 * i - 0.03 * j;
    f.command.velocity[j] = -0.5 + 0.25 * j + i;
  }
  f.command.buttons = kButtonRecord | (i % 2 ? kButtonSuccess : 0u);
  return f;
}

}  // namespace bc::db
