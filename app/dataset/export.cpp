// `dataset export`: the store's demos as a robomimic HDF5 dataset (the file
// layout is formats/robomimic_hdf5.hpp; this is the store glue).
//
// Actions are the training targets of engine/nn/windows.hpp WindowTarget:
// a[t+1] - a[t] (delta) or a[t+1] (position), for t = 0 .. T-2; the last step,
// which has no next reading, holds still (delta 0, position a[T-1]).
#include <algorithm>
#include <map>
#include <set>

#include "app/common/error.hpp"
#include "app/dataset/robomimic.hpp"
#include "app/services/provenance.hpp"
#include "engine/nn/split.hpp"
#include "engine/nn/windows.hpp"
#include "formats/robomimic_hdf5.hpp"

namespace bc::app {
namespace {

constexpr const char* kActionDefinition =
    "actions[t] = joint_pos[t+1] - joint_pos[t] (delta) or joint_pos[t+1] (position), radians, "
    "the station's training targets; the last step holds still (delta 0, position joint_pos[T-1])";

/// The demos `selection` names, in id order, never an excluded one (`demos
/// exclude`): complete and all pass over them, an id of one is refused.
/// CliError when it names none, or an id the store does not hold or that has
/// no frames.
std::vector<DemoInfo> SelectDemos(const db::Store& store, const DemoSelection& selection) {
  std::vector<DemoInfo> all = store.ListDemos();
  std::vector<DemoInfo> out;
  if (selection.kind != DemoSelection::Kind::kIds) {
    const bool complete = selection.kind == DemoSelection::Kind::kComplete;
    for (DemoInfo& d : all) {
      if (d.frame_count < 1 || d.excluded) continue;
      if (complete && d.status != DemoStatus::kComplete) continue;
      out.push_back(std::move(d));
    }
    if (out.empty()) {
      throw CliError(std::string("--demos ") + (complete ? "complete" : "all") + ": no " +
                     (complete ? "complete " : "") + "demos with frames (and not excluded) in " +
                     store.path());
    }
    return out;
  }
  std::set<std::int64_t> ids;
  for (const auto& [lo, hi] : selection.ranges) {
    for (std::int64_t id = lo; id <= hi; ++id) ids.insert(id);
  }
  for (DemoInfo& d : all) {
    if (!ids.count(d.id)) continue;
    if (d.frame_count < 1) throw CliError("demo " + std::to_string(d.id) + " has no frames");
    if (d.excluded) {
      throw CliError("demo " + std::to_string(d.id) + " is excluded (" + d.excluded->reason +
                     "); bcstation demos include " + std::to_string(d.id) + " exports it again");
    }
    ids.erase(d.id);
    out.push_back(std::move(d));
  }
  if (!ids.empty())
    throw CliError("no demo " + std::to_string(*ids.begin()) + " in " + store.path());
  return out;
}

std::string CalibrationHash(const DemoInfo& d) {
  const std::string prefix = "calibration ";
  return d.config.rfind(prefix, 0) == 0 ? d.config.substr(prefix.size()) : "";
}

nlohmann::json EnvArgs(const db::Store& store, const std::vector<DemoInfo>& demos, ActionRep rep) {
  std::set<std::string> drivers, benches, hashes;
  for (const DemoInfo& d : demos) {
    drivers.insert(d.driver);
    if (!d.bench.empty()) benches.insert(d.bench);
    if (const std::string h = CalibrationHash(d); !h.empty()) hashes.insert(h);
  }
  nlohmann::json bench_json = nlohmann::json::object();
  for (const std::string& id : benches) {
    const auto json = store.BenchJson(id);
    bench_json[id] = json ? nlohmann::json::parse(*json) : nlohmann::json(nullptr);
  }
  const std::string driver = drivers.size() == 1 ? *drivers.begin() : "mixed";
  nlohmann::json kwargs = {
      {"driver", driver},
      {"drivers", drivers},
      {"arm", driver == "sim" ? "simulated AL5D" : "Lynxmotion AL5D"},
      {"camera",
       {{"name", "wrist_rgb"},
        {"height", kFrameSide},
        {"width", kFrameSide},
        {"channels", 3},
        {"format", "RGB uint8, row-major HWC"}}},
      {"control_rate_hz", 1.0 / kTickSeconds},
      {"joint_names", kJointNames},
      {"joint_units", "radians"},
      {"joint_key", "joint_pos"},
      {"action_rep", std::string(ToString(rep))},
      {"action_definition", kActionDefinition},
      {"benches", bench_json},
      {"calibration_hashes", hashes},
  };
  if (benches.size() == 1) kwargs["bench"] = *benches.begin();
  if (hashes.size() == 1) kwargs["calibration_hash"] = *hashes.begin();
  // robomimic reads env_meta["type"] (EnvUtils.get_env_type: EnvType
  // ROBOSUITE_TYPE 1, GYM_TYPE 2, IG_MOMART_TYPE 3). The station is no
  // robosuite env, and 1 would send a reader down robosuite's paths (its
  // controller configs, robosuite.make); 2, gym's, is the generic one:
  // is_robosuite_env() is false and an env is only made if the reader asks
  // for rollouts, which need the station's simulator anyway.
  return {{"env_name", driver == "sim" ? std::string("bcstation-sim") : "bcstation-" + driver},
          {"type", 2},
          {"env_type", "bcstation"},
          {"env_version", StationVersion()},
          {"env_kwargs", kwargs}};
}

formats::RobomimicDemo ToRobomimic(const DemoInfo& info, std::vector<FrameRecord> frames,
                                   ActionRep rep, int index) {
  // WindowTarget reads the joints only; the frames go straight to the file's demo.
  nn::DemoData d;
  d.id = info.id;
  d.offset = info.offset;
  d.joints.reserve(frames.size());
  for (const FrameRecord& f : frames) d.joints.push_back(f.joints);
  formats::RobomimicDemo out;
  out.name = "demo_" + std::to_string(index);
  const int t = static_cast<int>(frames.size());
  out.frames.reserve(frames.size());
  for (const FrameRecord& f : frames) out.frames.push_back(f.frame);
  out.actions.reserve(frames.size());
  for (int i = 0; i + 1 < t; ++i) out.actions.push_back(nn::WindowTarget(d, i, rep));
  Joints hold{};
  if (rep == ActionRep::kPosition) hold = d.joints.back();
  out.actions.push_back(hold);
  out.success = info.status == DemoStatus::kComplete;
  out.attrs = {{"bc_demo_id", info.id},
               {"seed", info.seed},
               {"placement", info.placement},
               {"placement_offset", info.offset},
               {"bench", info.bench},
               {"status", std::string(ToString(info.status))},
               {"driver", info.driver},
               {"operator", info.operator_name},
               {"started_ms", info.started_ms},
               {"ended_ms", info.ended_ms},
               {"achieved_hz", info.achieved_hz},
               {"late_ticks", info.late_ticks},
               {"config", info.config},
               {"fault", info.fault},
               {"notes", info.notes}};
  if (const std::string h = CalibrationHash(info); !h.empty()) out.attrs["calibration_hash"] = h;
  out.joints = std::move(d.joints);
  return out;
}

}  // namespace

DatasetExported ExportDataset(const db::Store& store, const DatasetExport& request,
                              const std::string& path) {
  const std::vector<DemoInfo> demos = SelectDemos(store, request.demos);
  // The split `train --split-seed S` makes of these demos (it skips demos of
  // fewer than 2 frames, as the trainer does).
  std::map<std::int64_t, std::string> names;
  for (std::size_t i = 0; i < demos.size(); ++i) names[demos[i].id] = "demo_" + std::to_string(i);
  std::map<std::string, std::vector<std::string>> masks;
  std::vector<nn::DemoKey> keys;
  for (const DemoInfo& d : demos) {
    if (d.frame_count >= 2) keys.push_back({d.id, d.offset});
    if (d.placement == "left" || d.placement == "right") masks[d.placement].push_back(names[d.id]);
  }
  masks.try_emplace("left");
  masks.try_emplace("right");
  DatasetExported result;
  result.split_note = "no train/valid/test keys: fewer than 3 demos of 2 frames or more";
  if (keys.size() >= 3) {
    const nn::DemoSplit split = nn::SplitDemos(keys, request.split_seed);
    for (const auto& [key, ids] : {std::pair{"train", &split.train}, std::pair{"valid", &split.val},
                                   std::pair{"test", &split.test}}) {
      auto& list = masks[key];
      for (std::int64_t id : *ids) list.push_back(names[id]);
      std::sort(list.begin(), list.end(), [](const std::string& x, const std::string& y) {
        return std::stol(x.substr(5)) < std::stol(y.substr(5));
      });
    }
    result.split_note = "split seed " + std::to_string(request.split_seed) + ": " +
                        std::to_string(split.train.size()) + " train, " +
                        std::to_string(split.val.size()) + " valid, " +
                        std::to_string(split.test.size()) + " test";
  }
  try {
    const nlohmann::json data_attrs = {
        {"env_args", EnvArgs(store, demos, request.rep).dump()},
        {"action_rep", std::string(ToString(request.rep))},
        {"action_definition", kActionDefinition},
        {"split_seed", request.split_seed},
        {"source", "bcstation " + StationVersion() + " " + CodeVersion()}};
    formats::RobomimicWriter writer(path, data_attrs);
    for (std::size_t i = 0; i < demos.size(); ++i) {
      formats::RobomimicDemo d =
          ToRobomimic(demos[i], store.LoadFrames(demos[i].id), request.rep, static_cast<int>(i));
      result.frames += static_cast<std::int64_t>(d.frames.size());
      writer.Add(d);
    }
    writer.Finish(masks);
  } catch (const formats::FormatError& e) {
    throw CliError(e.what());
  }
  result.demos = static_cast<int>(demos.size());
  return result;
}

}  // namespace bc::app
