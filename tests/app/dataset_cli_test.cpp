// `bcstation dataset export|import|info` end to end: the exported file read
// back with the HDF5 library and checked group by group against the store,
// hand-made robomimic files imported or refused, and the round trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "db/store.hpp"
#include "engine/nn/split.hpp"
#include "engine/nn/windows.hpp"
#include "tests/app/cli_run.hpp"
#include "tests/formats/hdf5_handmade.hpp"

namespace bc::testing {
namespace {

class DatasetCli : public CliFixture {
 protected:
  DatasetCli() : CliFixture("dataset") {}
  void SetUp() override {
    CliFixture::SetUp();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  /// Five sim demos (left, right, ...) and one discarded demo.
  void Collect() {
    const RunResult r =
        Bcstation("collect --sim --count 5 --placement alternate --seed 3 --db " + db_);
    ASSERT_EQ(r.code, 0) << r.out;
    db::Store store(db_);
    DemoInfo info;
    info.driver = "sim";
    info.placement = "left";
    info.offset = -1.0;
    auto w = store.BeginDemo(info);
    FrameRecord f;
    ASSERT_TRUE(w->Append(f));
    DemoInfo done = info;
    done.status = DemoStatus::kDiscarded;
    ASSERT_TRUE(w->Finish(done));
  }
  std::string In(const std::string& name) const { return (dir_ / name).string(); }
};

std::vector<std::int64_t> DemoIds(const std::string& db) {
  std::vector<std::int64_t> ids;
  for (const DemoInfo& d : db::Store::OpenReadOnly(db).ListDemos()) ids.push_back(d.id);
  return ids;
}

TEST_F(DatasetCli, ExportReadBackGroupByGroupMatchesTheStore) {
  Collect();
  for (const std::string rep : {"delta", "position"}) {
    SCOPED_TRACE(rep);
    const std::string out = In(rep + ".hdf5");
    const RunResult r = Bcstation("dataset export --db " + db_ + " --rep " + rep + " -o " + out);
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_EQ(Lines(r.out), 1) << r.out;
    const db::Store store = db::Store::OpenReadOnly(db_);
    std::vector<DemoInfo> complete;
    for (const DemoInfo& d : store.ListDemos()) {
      if (d.status == DemoStatus::kComplete) complete.push_back(d);
    }
    ASSERT_EQ(complete.size(), 5u);  // the discarded demo is left out
    H5 f(OpenH5(out), H5Fclose);
    ASSERT_GE(f.id, 0);
    std::int64_t total = 0;
    std::vector<nn::DemoKey> keys;
    std::map<std::int64_t, std::string> name_of;
    for (std::size_t i = 0; i < complete.size(); ++i) {
      const DemoInfo& info = complete[i];
      const std::string g = "data/demo_" + std::to_string(i);
      SCOPED_TRACE(g);
      name_of[info.id] = "demo_" + std::to_string(i);
      keys.push_back({info.id, info.offset});
      const std::vector<FrameRecord> frames = store.LoadFrames(info.id);
      const auto t = static_cast<hsize_t>(frames.size());
      total += static_cast<std::int64_t>(t);
      EXPECT_EQ(NumberAttrOf<std::int64_t>(f, g, "num_samples", H5T_NATIVE_INT64),
                static_cast<std::int64_t>(t));
      EXPECT_EQ(NumberAttrOf<std::int64_t>(f, g, "bc_demo_id", H5T_NATIVE_INT64), info.id);
      EXPECT_EQ(NumberAttrOf<std::uint64_t>(f, g, "seed", H5T_NATIVE_UINT64), info.seed);
      EXPECT_EQ(NumberAttrOf<double>(f, g, "placement_offset", H5T_NATIVE_DOUBLE), info.offset);
      EXPECT_EQ(StringAttrOf(f, g, "bench"), info.bench);
      EXPECT_EQ(StringAttrOf(f, g, "status"), "complete");
      for (const char* obs : {"/obs/", "/next_obs/"}) {
        EXPECT_EQ(DimsOf(f, g + obs + "wrist_rgb"), (std::vector<hsize_t>{t, 64, 64, 3}));
        EXPECT_EQ(DtypeOf(f, g + obs + "wrist_rgb"), "uint8");
        EXPECT_EQ(DimsOf(f, g + obs + "joint_pos"), (std::vector<hsize_t>{t, 6}));
        EXPECT_EQ(DtypeOf(f, g + obs + "joint_pos"), "float64");
      }
      EXPECT_EQ(DimsOf(f, g + "/actions"), (std::vector<hsize_t>{t, 6}));
      const auto rgb = ReadAll<std::uint8_t>(f, g + "/obs/wrist_rgb", H5T_NATIVE_UINT8);
      const auto next_rgb = ReadAll<std::uint8_t>(f, g + "/next_obs/wrist_rgb", H5T_NATIVE_UINT8);
      const auto joints = ReadAll<double>(f, g + "/obs/joint_pos", H5T_NATIVE_DOUBLE);
      const auto next_joints = ReadAll<double>(f, g + "/next_obs/joint_pos", H5T_NATIVE_DOUBLE);
      const auto actions = ReadAll<double>(f, g + "/actions", H5T_NATIVE_DOUBLE);
      ASSERT_EQ(rgb.size(), t * kFrameBytes);
      ASSERT_EQ(actions.size(), t * 6);
      nn::DemoData d;
      for (const FrameRecord& fr : frames) {
        d.frames.push_back(fr.frame);
        d.joints.push_back(fr.joints);
      }
      for (std::size_t s = 0; s < t; ++s) {
        const std::size_t n = std::min<std::size_t>(s + 1, t - 1);
        ASSERT_TRUE(std::equal(frames[s].frame.rgb.begin(), frames[s].frame.rgb.end(),
                               rgb.begin() + s * kFrameBytes));
        ASSERT_TRUE(std::equal(frames[n].frame.rgb.begin(), frames[n].frame.rgb.end(),
                               next_rgb.begin() + s * kFrameBytes));
        const Joints target = s + 1 < t
                                  ? nn::WindowTarget(d, static_cast<int>(s), *ParseActionRep(rep))
                              : rep == "delta" ? Joints{}
                                               : frames.back().joints;
        for (int j = 0; j < 6; ++j) {
          ASSERT_EQ(joints[s * 6 + j], frames[s].joints[j]);
          ASSERT_EQ(next_joints[s * 6 + j], frames[n].joints[j]);
          ASSERT_EQ(actions[s * 6 + j], target[j]) << "step " << s << " joint " << j;
        }
      }
      std::vector<double> rewards(t, 0.0);
      rewards.back() = 1.0;
      std::vector<std::int64_t> dones(t, 0);
      dones.back() = 1;
      EXPECT_EQ(ReadAll<double>(f, g + "/rewards", H5T_NATIVE_DOUBLE), rewards);
      EXPECT_EQ(ReadAll<std::int64_t>(f, g + "/dones", H5T_NATIVE_INT64), dones);
    }
    EXPECT_EQ(NumberAttrOf<std::int64_t>(f, "data", "total", H5T_NATIVE_INT64), total);
    EXPECT_EQ(StringAttrOf(f, "data", "action_rep"), rep);
    const auto env = nlohmann::json::parse(StringAttrOf(f, "data", "env_args"));
    EXPECT_EQ(env["env_name"], "bcstation-sim");
    EXPECT_EQ(env["env_kwargs"]["action_rep"], rep);
    EXPECT_EQ(env["env_kwargs"]["bench"], "bench:1");
    EXPECT_EQ(env["env_kwargs"]["camera"]["height"], 64);
    EXPECT_EQ(env["env_kwargs"]["control_rate_hz"], 10.0);
    EXPECT_EQ(env["env_kwargs"]["joint_units"], "radians");
    EXPECT_EQ(env["env_kwargs"]["joint_names"].size(), 6u);
    EXPECT_TRUE(env["env_kwargs"]["benches"]["bench:1"].is_object());
    // Filter keys: the split `train --split-seed 0` makes, and the placements.
    const nn::DemoSplit split = nn::SplitDemos(keys, 0);
    const auto names = [&](const std::vector<std::int64_t>& ids) {
      std::vector<std::string> out;
      for (std::int64_t id : ids) out.push_back(name_of[id]);
      std::sort(out.begin(), out.end());
      return out;
    };
    EXPECT_EQ(NamesOf(f, "mask/train"), names(split.train));
    EXPECT_EQ(NamesOf(f, "mask/valid"), names(split.val));
    EXPECT_EQ(NamesOf(f, "mask/test"), names(split.test));
    EXPECT_EQ(NamesOf(f, "mask/left"), (std::vector<std::string>{"demo_0", "demo_2", "demo_4"}));
    EXPECT_EQ(NamesOf(f, "mask/right"), (std::vector<std::string>{"demo_1", "demo_3"}));
  }
}

TEST_F(DatasetCli, ExportThenImportGivesByteIdenticalFramesAndJoints) {
  Collect();
  const std::string out = In("round.hdf5");
  ASSERT_EQ(Bcstation("dataset export --demos all --db " + db_ + " -o " + out).code, 0);
  const std::string db2 = In("second.db");
  const RunResult r = Bcstation("dataset import " + out + " --db " + db2);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(Lines(r.out), 1) << r.out;
  const db::Store a = db::Store::OpenReadOnly(db_);
  const db::Store b = db::Store::OpenReadOnly(db2);
  const auto da = a.ListDemos();
  const auto db = b.ListDemos();
  ASSERT_EQ(da.size(), 6u);  // --demos all takes the discarded demo too
  ASSERT_EQ(db.size(), da.size());
  for (std::size_t i = 0; i < da.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(db[i].offset, da[i].offset);
    EXPECT_EQ(db[i].placement, da[i].placement);
    EXPECT_EQ(db[i].seed, da[i].seed);
    EXPECT_EQ(db[i].bench, da[i].bench);
    EXPECT_EQ(db[i].status, da[i].status);
    EXPECT_EQ(db[i].driver, da[i].driver);
    EXPECT_EQ(db[i].config, da[i].config);
    EXPECT_NE(db[i].notes.find("imported from round.hdf5 data/demo_" + std::to_string(i)),
              std::string::npos)
        << db[i].notes;
    const auto fa = a.LoadFrames(da[i].id);
    const auto fb = b.LoadFrames(db[i].id);
    ASSERT_EQ(fa.size(), fb.size());
    for (std::size_t s = 0; s < fa.size(); ++s) {
      ASSERT_EQ(fa[s].frame.rgb, fb[s].frame.rgb) << "frame " << s;
      ASSERT_EQ(fa[s].joints, fb[s].joints) << "frame " << s;  // bit for bit
    }
  }
  EXPECT_EQ(b.BenchJson("bench:1"), a.BenchJson("bench:1"));
  EXPECT_EQ(Bcstation("db check --db " + db2).code, 0);
}

TEST_F(DatasetCli, ImportsAHandMadeRobomimicFileIgnoringExtraKeys) {
  const std::string file = In("lift.hdf5");
  WriteHandMadeFile(file, {3, 5});
  const RunResult refused = Bcstation("dataset import " + file + " --db " + db_);
  EXPECT_EQ(refused.code, 1);
  EXPECT_EQ(Lines(refused.out), 1) << refused.out;
  EXPECT_NE(refused.out.find("demo_0 has no placement"), std::string::npos) << refused.out;
  EXPECT_FALSE(std::filesystem::exists(db_));  // refused before the store was made
  const RunResult r = Bcstation("dataset import " + file + " --placement right --db " + db_);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out, "imported 2 demos (8 frames) from " + file + " as demos 1..2\n");
  const db::Store store = db::Store::OpenReadOnly(db_);
  const auto demos = store.ListDemos();
  ASSERT_EQ(demos.size(), 2u);
  EXPECT_EQ(demos[1].placement, "right");
  EXPECT_EQ(demos[1].status, DemoStatus::kComplete);
  EXPECT_EQ(demos[1].frame_count, 5);
  EXPECT_EQ(demos[1].notes, "imported from lift.hdf5 data/demo_1");
  EXPECT_NE(demos[1].config.find("\"Lift\""), std::string::npos) << demos[1].config;
  const auto frames = store.LoadFrames(demos[1].id);
  EXPECT_EQ(frames[2].frame.rgb[5], static_cast<std::uint8_t>(2 * 7 + 2 * kFrameBytes + 5));
  EXPECT_EQ(frames[4].joints[3], double(4.0f + 3.0f / 10.0f));
}

TEST_F(DatasetCli, RefusesAWrongImageShapeLeavingTheStoreUnchanged) {
  Collect();
  const auto before = DemoIds(db_);
  const std::string file = In("big.hdf5");
  {
    H5 f(CreateH5(file), H5Fclose);
    PutDemo(f, "demo_0", 3, 64, 6, "wrist_rgb", "joint_pos");
    PutDemo(f, "demo_3", 3, 84, 6, "wrist_rgb", "joint_pos");
  }
  const RunResult r = Bcstation("dataset import " + file + " --placement left --db " + db_);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out, "bcstation: " + file + ": demo_3/obs/wrist_rgb is 84x84x3, need 64x64x3\n");
  EXPECT_EQ(DemoIds(db_), before);
}

TEST_F(DatasetCli, RefusesAWrongActionWidthLeavingTheStoreUnchanged) {
  Collect();
  const auto before = DemoIds(db_);
  const std::string file = In("wide.hdf5");
  {
    H5 f(CreateH5(file), H5Fclose);
    PutDemo(f, "demo_0", 3);
    PutDemo(f, "demo_1", 4, 64, 7);
  }
  const RunResult r = Bcstation("dataset import " + file + " --placement left --db " + db_);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out, "bcstation: " + file + ": demo_1/actions is 7 wide, need 6 (one per joint)\n");
  EXPECT_EQ(DemoIds(db_), before);
  // Nor does a file that is not HDF5 at all.
  const RunResult text = Bcstation("dataset import " + db_ + ".txt --db " + db_);
  EXPECT_EQ(text.code, 1);
  EXPECT_EQ(Lines(text.out), 1) << text.out;
  EXPECT_EQ(DemoIds(db_), before);
}

TEST_F(DatasetCli, InfoPrintsWhatGetDatasetInfoPrints) {
  const std::string file = In("small.hdf5");
  WriteHandMadeFile(file, {3, 5});
  const RunResult r = Bcstation("dataset info " + file);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out,
            "total transitions: 8\n"
            "total trajectories: 2\n"
            "traj length mean: 4\n"
            "traj length std: 1\n"
            "traj length min: 3\n"
            "traj length max: 5\n"
            "action min: 0.01\n"
            "action max: 0.01\n"
            "\n"
            "==== Filter Keys ====\n"
            "filter key train with 1 demos\n"
            "filter key valid with 1 demos\n"
            "\n"
            "==== Env Meta ====\n"
            "{\n"
            "    \"env_kwargs\": {\n"
            "        \"control_freq\": 20\n"
            "    },\n"
            "    \"env_name\": \"Lift\",\n"
            "    \"type\": 1\n"
            "}\n"
            "\n"
            "==== Dataset Structure ====\n"
            "episode demo_0 with 3 transitions\n"
            "    key: actions with shape (3, 6) float64\n"
            "    key: dones with shape (3,) int64\n"
            "    key: next_obs\n"
            "        mod robot0_eef_pos with shape (3, 3) float64\n"
            "    key: obs\n"
            "        mod agentview_image with shape (3, 64, 64, 3) uint8\n"
            "        mod robot0_eef_pos with shape (3, 3) float64\n"
            "        mod robot0_joint_pos with shape (3, 6) float32\n"
            "    key: rewards with shape (3,) float64\n"
            "    key: states with shape (3, 32) float64\n");
}

TEST_F(DatasetCli, ExportRefusesABadSelectionAndAnExistingFile) {
  Collect();
  const std::string out = In("x.hdf5");
  RunResult r = Bcstation("dataset export --demos 2,x --db " + db_ + " -o " + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(Lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("'x' is not a demo id or range"), std::string::npos) << r.out;
  r = Bcstation("dataset export --demos 2-3,99 --db " + db_ + " -o " + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("no demo 99"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(out));
  ASSERT_EQ(Bcstation("dataset export --demos 2-3 --db " + db_ + " -o " + out).code, 0);
  r = Bcstation("dataset export --db " + db_ + " -o " + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(Lines(r.out), 1) << r.out;
  const RunResult info = Bcstation("dataset info " + out);
  EXPECT_NE(info.out.find("total trajectories: 2\n"), std::string::npos) << info.out;
  // Two demos cannot be split 80/10/10: placements only.
  EXPECT_NE(info.out.find("filter key left with 1 demos\nfilter key right with 1 demos\n\n"),
            std::string::npos)
      << info.out;
  EXPECT_EQ(info.out.find("filter key train"), std::string::npos) << info.out;
}

}  // namespace
}  // namespace bc::testing
