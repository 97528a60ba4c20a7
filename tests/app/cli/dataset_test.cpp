// `bcstation dataset export|import|info` end to end: the exported file read
// back with the HDF5 library and checked group by group against the store,
// hand-made robomimic files imported or refused, and the round trip.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <tuple>

#include "app/dataset/robomimic.hpp"
#include "app/sweep/card.hpp"
#include "app/sweep/experiment.hpp"
#include "db/store.hpp"
#include "engine/nn/split.hpp"
#include "engine/nn/windows.hpp"
#include "tests/app/cli/cli_run.hpp"
#include "tests/formats/hdf5_handmade.hpp"
#include "tests/test_paths.hpp"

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
    EXPECT_EQ(env["type"], 2);  // robomimic's EnvType.GYM_TYPE: EnvUtils.get_env_type reads it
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
    EXPECT_FALSE(da[i].imported);
    EXPECT_TRUE(db[i].imported);  // demos.origin, which no attribute of the file sets
    EXPECT_NE(db[i].notes.find("imported from round.hdf5 data/demo_" + std::to_string(i)),
              std::string::npos)
        << db[i].notes;
    const auto fa = a.LoadFrames(da[i].id);
    const auto fb = b.LoadFrames(db[i].id);
    ASSERT_EQ(fa.size(), fb.size());
    EXPECT_EQ(db[i].start_pose, fb.front().joints);
    for (std::size_t s = 0; s < fa.size(); ++s) {
      ASSERT_EQ(fa[s].frame.rgb, fb[s].frame.rgb) << "frame " << s;
      ASSERT_EQ(fa[s].joints, fb[s].joints) << "frame " << s;  // bit for bit
    }
  }
  EXPECT_EQ(b.BenchJson("bench:1"), a.BenchJson("bench:1"));
  EXPECT_EQ(Bcstation("db check --db " + db2).code, 0);
  // The imported demos say driver sim and bench:1, yet a sim sweep pools
  // only demos this station records, and the card says where they came from.
  const RunResult plan = Bcstation(
      "experiment plan --sim --quiet --counts 1 --reps delta --seeds 0 --pool 3 --db " + db2);
  ASSERT_EQ(plan.code, 0) << plan.out;
  const db::Store c = db::Store::OpenReadOnly(db2);
  const app::ExperimentConfig config =
      app::ExperimentConfig::FromJson(c.ListExperiments().at(0).config_json);
  for (const std::int64_t id : config.demo_ids) EXPECT_FALSE(c.GetDemo(id).imported) << id;
  const reports::CardData card = app::LoadCardData(c, c.ListExperiments().at(0).id);
  EXPECT_EQ(card.pool_sources,
            (std::vector<std::string>{"3 recorded by this station (driver sim, bench bench:1)"}));
  EXPECT_FALSE(card.pool_imported);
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
  EXPECT_EQ(frames[4].joints[3], 4.0 / 64 + 3.0 / 16);
  // demos list says where each came from.
  const RunResult list = Bcstation("demos list --db " + db_);
  ASSERT_EQ(list.code, 0) << list.out;
  EXPECT_EQ(Lines(list.out), 2) << list.out;
  EXPECT_NE(list.out.find("  imported\n"), std::string::npos) << list.out;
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
            "action min: 0\n"
            "action max: 0.015625\n"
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

/// One demo of `t` steps in the station's keys (wrist_rgb, joint_pos),
/// placed left, with the attribute `key` set to `value` when given.
void WriteOneDemo(const std::string& path, int t, const std::string& key = "", double value = 0.0) {
  H5 f(CreateH5(path), H5Fclose);
  PutDemo(f, "demo_0", t, 64, 6, "wrist_rgb", "joint_pos");
  PutDoubleAttr(f, "data/demo_0", "placement_offset", -1.0);
  if (!key.empty()) PutDoubleAttr(f, "data/demo_0", key, value);
}

/// What CheckImport (the whole validation of `dataset import`) says of `file`.
std::string ImportRefusal(const std::string& file, bool accept_actions = false) {
  try {
    const formats::RobomimicReader reader(file);
    app::ImportRequest request;
    request.file = file;
    request.accept_actions = accept_actions;
    (void)app::CheckImport(reader, request);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "accepted";
}

// Every value read from a file gets the checks a flag gets: one line naming
// the demo, the field and the value; nothing stored.
TEST_F(DatasetCli, RefusesAttributesAndJointsOutOfRangeNamingDemoFieldAndValue) {
  const std::string file = In("odd.hdf5");
  for (const auto& [key, value, want] :
       {std::tuple{"started_ms", 1e300,
                   "demo_0 started_ms 1e+300 is not a whole number in "
                   "0..4102444800000"},
        std::tuple{"achieved_hz", std::nan(""),
                   "demo_0 achieved_hz NaN or infinite is out of range 0..1000"},
        std::tuple{"late_ticks", 1e30, "demo_0 late_ticks 1e+30 is not a whole number in 0..3"},
        std::tuple{"seed", -1.0,
                   "demo_0 seed -1.0 is not a seed (a whole number in [0, "
                   "18446744073709551615])"}}) {
    SCOPED_TRACE(key);
    WriteOneDemo(file, 3, key, value);
    EXPECT_EQ(ImportRefusal(file), file + ": " + want);
  }
  for (const double joint : {70000.0, 1e300}) {
    WriteOneDemo(file, 3);
    {
      H5 f(H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
      H5Ldelete(f, "data/demo_0/obs/joint_pos", H5P_DEFAULT);
      std::vector<double> j(18, 0.0);
      j[7] = joint;  // step 1, shoulder
      PutDataset(f, "data/demo_0/obs/joint_pos", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3, 6},
                 j.data());
    }
    EXPECT_EQ(ImportRefusal(file, true),
              file + ": demo_0/obs/joint_pos step 1 shoulder " +
                  (joint > 1e6 ? "1e+300" : "70000") +
                  " rad is outside the arm's limits -0.8..1.4 (limits plus 0.2 rad)");
  }
  // The command says it in one line, exits 1 and makes no store.
  WriteOneDemo(file, 3, "started_ms", 1e300);
  const RunResult r = Bcstation("dataset import " + file + " --db " + db_);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out, "bcstation: " + file +
                       ": demo_0 started_ms 1e+300 is not a whole number in "
                       "0..4102444800000\n");
  EXPECT_FALSE(std::filesystem::exists(db_));
}

// Random actions are not the joints' deltas: refused with the demo, the step
// and the size, unless --accept-actions says so on purpose.
TEST_F(DatasetCli, RefusesActionsThatDisagreeWithTheJoints) {
  const std::string file = In("random.hdf5");
  WriteOneDemo(file, 4);
  {
    H5 f(H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    H5 ds(H5Dopen2(f, "data/demo_0/actions", H5P_DEFAULT), H5Dclose);
    std::vector<double> a(24, 1.0 / 64);
    a[6 * 2 + 4] = 0.5;  // step 2, wrist roll
    ASSERT_GE(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, a.data()), 0);
  }
  RunResult r = Bcstation("dataset import " + file + " --db " + db_);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.out, "bcstation: " + file +
                       ": demo_0/actions disagree with the joints at step 2 by 0.484375 rad "
                       "(delta: actions[t] = joints[t+1] - joints[t], nor as the other "
                       "representation); --accept-actions imports it anyway\n");
  EXPECT_FALSE(std::filesystem::exists(db_));
  r = Bcstation("dataset import " + file + " --accept-actions --db " + db_);
  EXPECT_EQ(r.code, 0) << r.out;
}

// The same demos twice are refused (a second run of one import, or an
// export of the store) unless copies are asked for, and a refused import
// leaves the store file byte for byte as it was.
TEST_F(DatasetCli, RefusesToImportTheSameDemosTwiceLeavingTheStoreByteForByte) {
  const std::string file = In("lift.hdf5");
  WriteHandMadeFile(file, {3, 5});
  ASSERT_EQ(Bcstation("dataset import " + file + " --placement left --db " + db_).code, 0);
  const std::string before = Slurp(db_);
  const RunResult again = Bcstation("dataset import " + file + " --placement left --db " + db_);
  EXPECT_EQ(again.code, 1);
  EXPECT_EQ(again.out,
            "bcstation: " + file + ": demo_0 holds the same frames and joints as demo 1 of " + db_ +
                " (imported before, or exported from it); --allow-copies stores a copy\n");
  EXPECT_EQ(Slurp(db_), before);
  EXPECT_EQ(DemoIds(db_), (std::vector<std::int64_t>{1, 2}));
  const RunResult copies =
      Bcstation("dataset import " + file + " --placement left --allow-copies --db " + db_);
  EXPECT_EQ(copies.code, 0) << copies.out;
  EXPECT_EQ(DemoIds(db_), (std::vector<std::int64_t>{1, 2, 3, 4}));
}

// A full disk part-way through (here the file size limit, which needs no
// root): nothing of the import is kept, no demo is left `recording`, and
// the run says so; the store file is byte for byte as it was.
TEST_F(DatasetCli, AFullDiskPartWayThroughAnImportKeepsNothing) {
  const std::string small = In("small.hdf5");
  WriteHandMadeFile(small, {2});
  ASSERT_EQ(Bcstation("dataset import " + small + " --placement left --db " + db_).code, 0);
  const std::string before = Slurp(db_);
  const std::string big = In("big.hdf5");
  WriteHandMadeFile(big, {60, 61, 62, 63});
  const RunResult r =
      RunShell("ulimit -f 1024; trap '' XFSZ; exec " + std::string(bc::testing::BinaryPath()) +
               " dataset import " + big + " --placement left --db " + db_ + " 2>&1 </dev/null");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(Lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("; nothing imported, " + db_ + " is as it was"), std::string::npos) << r.out;
  EXPECT_EQ(Slurp(db_), before);
  EXPECT_EQ(DemoIds(db_), (std::vector<std::int64_t>{1}));
  EXPECT_EQ(Bcstation("db check --db " + db_).code, 0);
}

// A bench id means what this station draws for it. A file that defines
// bench:7 otherwise has its bench stored under an id of its own, and the
// station's bench:7 still records.
TEST_F(DatasetCli, AFilesBenchNeverTakesAnIdTheStationOwns) {
  const std::string file = In("bench.hdf5");
  WriteOneDemo(file, 3);
  {
    H5 f(H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    PutStringAttr(f, "data", "env_args",
                  R"({"env_name": "x", "env_kwargs": {"benches": {"bench:7": {"mode": "mine"}}}})");
    PutStringAttr(f, "data/demo_0", "bench", "bench:7");
  }
  const RunResult r = Bcstation("dataset import " + file + " --db " + db_);
  ASSERT_EQ(r.code, 0) << r.out;
  {
    const db::Store store = db::Store::OpenReadOnly(db_);
    const DemoInfo d = store.ListDemos().at(0);
    EXPECT_EQ(d.bench.rfind("imported:", 0), 0u) << d.bench;
    EXPECT_EQ(store.BenchJson(d.bench), R"({"mode":"mine"})");
    EXPECT_FALSE(store.BenchJson("bench:7"));
    EXPECT_TRUE(d.imported);
  }
  const RunResult c = Bcstation("collect --sim --count 1 --bench bench:7 --db " + db_);
  EXPECT_EQ(c.code, 0) << c.out;
}

// An export that meets a full disk (here the file size limit, no root
// needed) says so in one line, exits 1 and leaves no file behind; HDF5's
// exit-time shutdown used to segfault on the file it could not close.
TEST_F(DatasetCli, AnExportUnderAFullDiskExitsOneAndLeavesNothing) {
  Collect();
  const std::filesystem::path out = dir_ / "out";
  std::filesystem::create_directories(out);
  const RunResult r = RunShell("ulimit -f 200; trap '' XFSZ; exec " +
                               std::string(bc::testing::BinaryPath()) + " dataset export --db " +
                               db_ + " -o " + (out / "x.hdf5").string() + " 2>&1 </dev/null");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(Lines(r.out), 1) << r.out;
  EXPECT_EQ(r.out.rfind("bcstation: " + (out / "x.hdf5").string() + ": HDF5 could not ", 0), 0u)
      << r.out;
  EXPECT_TRUE(std::filesystem::is_empty(out));
}

// A FIFO as input is refused at once by import and info.
TEST_F(DatasetCli, RefusesAFifoAtOnce) {
  const std::string fifo = In("pipe.hdf5");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& cmd : {"import --db " + db_, std::string("info")}) {
    const RunResult r = RunShell("timeout 10 " + std::string(bc::testing::BinaryPath()) +
                                 " dataset " + cmd + " " + fifo + " 2>&1 </dev/null");
    EXPECT_EQ(r.code, 1) << cmd;
    EXPECT_EQ(r.out, "bcstation: " + fifo + ": a FIFO, not a regular file\n") << cmd;
  }
}

}  // namespace
}  // namespace bc::testing
