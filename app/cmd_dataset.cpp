// `bcstation dataset export|import|info`: demos as robomimic HDF5 datasets
// (formats/robomimic_hdf5.hpp holds the file layout; this is the store glue).
//
// Actions are the training targets of engine/nn/windows.hpp WindowTarget:
// a[t+1] - a[t] (delta) or a[t+1] (position), for t = 0 .. T-2; the last step,
// which has no next reading, holds still (delta 0, position a[T-1]).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <set>

#include "app/cli.hpp"
#include "app/dataset.hpp"
#include "app/output_file.hpp"
#include "app/services.hpp"
#include "engine/nn/split.hpp"
#include "engine/nn/windows.hpp"
#include "engine/recorder.hpp"
#include "formats/robomimic_hdf5.hpp"

namespace bc::app {
namespace {

constexpr std::int64_t kMaxId = std::numeric_limits<std::int64_t>::max();

constexpr const char* kActionDefinition =
    "actions[t] = joint_pos[t+1] - joint_pos[t] (delta) or joint_pos[t+1] (position), radians, "
    "the station's training targets; the last step holds still (delta 0, position joint_pos[T-1])";

struct DatasetArgs {
  std::string db = kDefaultDb;
  std::string demos = "complete";
  std::string rep = "delta";
  std::uint64_t split_seed = 0;
  std::string file;
  bool force = false;
  std::string placement;  ///< import: for demos whose file does not say
  std::string image_key;
  std::string joint_key;
};

/// SEL: "complete" (every complete demo), "all" (every demo with frames), or
/// ids and ranges "3,5-9".
std::vector<DemoInfo> SelectDemos(const db::Store& store, const std::string& sel) {
  std::vector<DemoInfo> all = store.ListDemos();
  std::vector<DemoInfo> out;
  if (sel == "complete" || sel == "all") {
    for (DemoInfo& d : all) {
      if (d.frame_count < 1) continue;
      if (sel == "complete" && d.status != DemoStatus::kComplete) continue;
      out.push_back(std::move(d));
    }
    if (out.empty()) {
      throw CliError("--demos " + sel + ": no " + (sel == "complete" ? "complete " : "") +
                     "demos with frames in " + store.path());
    }
    return out;
  }
  std::set<std::int64_t> ids;
  std::size_t pos = 0;
  while (pos <= sel.size()) {
    const std::size_t comma = std::min(sel.find(',', pos), sel.size());
    const std::string part = sel.substr(pos, comma - pos);
    const std::size_t dash = part.find('-', 1);
    const std::string lo_text = part.substr(0, dash);
    const std::string hi_text = dash == std::string::npos ? lo_text : part.substr(dash + 1);
    const auto bad = [&] {
      return CliError("--demos '" + sel + "': '" + part +
                      "' is not a demo id or range (use complete, all, or ids like 3,5-9)");
    };
    if (!IntProblem(lo_text, 1, kMaxId).empty() || !IntProblem(hi_text, 1, kMaxId).empty()) {
      throw bad();
    }
    const std::int64_t lo = std::stoll(lo_text), hi = std::stoll(hi_text);
    if (hi < lo || hi - lo >= 100000) throw bad();
    for (std::int64_t id = lo; id <= hi; ++id) ids.insert(id);
    pos = comma + 1;
  }
  for (DemoInfo& d : all) {
    if (!ids.count(d.id)) continue;
    if (d.frame_count < 1) throw CliError("demo " + std::to_string(d.id) + " has no frames");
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
  return {{"env_name", driver == "sim" ? std::string("bcstation-sim") : "bcstation-" + driver},
          {"env_type", "bcstation"},
          {"env_version", BCSTATION_VERSION},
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
        {"source", "bcstation " + std::string(BCSTATION_VERSION) + " " + CodeVersion()}};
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

namespace {

void RunExport(const DatasetArgs& a) {
  DatasetExport request;
  const auto rep = ParseActionRep(a.rep);
  if (!rep) throw CliError("--rep '" + a.rep + "': use delta or position");
  request.rep = *rep;
  request.demos = a.demos;
  request.split_seed = a.split_seed;
  const OutputPolicy policy{a.force, a.db};
  CheckOutputTarget(a.file, policy);  // before any work
  db::Store store = db::Store::OpenReadOnly(a.db);
  OutputFile out(a.file, policy);
  DatasetExported r;
  try {
    r = ExportDataset(store, request, out.temp_path());
  } catch (const CliError& e) {
    // The writer names the temporary; the user knows the target.
    std::string what = e.what();
    const std::size_t at = what.find(out.temp_path());
    if (at != std::string::npos) what.replace(at, out.temp_path().size(), a.file);
    throw CliError(what);
  }
  out.Commit();
  std::printf("wrote %d demos (%lld frames, %s actions) to %s; %s\n", r.demos,
              static_cast<long long>(r.frames), std::string(ToString(request.rep)).c_str(),
              a.file.c_str(), r.split_note.c_str());
}

/// A demo of the file, checked and ready to store.
struct Incoming {
  std::string name;
  formats::DemoLayout layout;
  double offset = 0.0;
};

std::optional<double> NumberAttr(const nlohmann::json& attrs, const char* key) {
  if (!attrs.contains(key) || !attrs[key].is_number()) return std::nullopt;
  return attrs[key].get<double>();
}

std::string StringAttr(const nlohmann::json& attrs, const char* key,
                       const std::string& otherwise = "") {
  if (!attrs.contains(key) || !attrs[key].is_string()) return otherwise;
  return attrs[key].get<std::string>();
}

void RunImport(const DatasetArgs& a) {
  std::optional<double> given;
  if (!a.placement.empty()) {
    given = ParsePlacement(a.placement);
    if (!given) throw CliError("--placement '" + a.placement + "': use left, right or -1..1");
  }
  const std::string source = std::filesystem::path(a.file).filename().string();
  std::vector<Incoming> demos;
  std::map<std::string, std::string> benches;  // id -> JSON, from env_args
  std::unique_ptr<formats::RobomimicReader> reader;
  try {
    reader = std::make_unique<formats::RobomimicReader>(a.file);
    const formats::RobomimicSummary& s = reader->summary();
    const auto in_mask = [&](const char* key, const std::string& demo) {
      const auto m = s.masks.find(key);
      return m != s.masks.end() && std::count(m->second.begin(), m->second.end(), demo) > 0;
    };
    if (!s.env_args.empty()) {
      nlohmann::json env;
      try {
        env = nlohmann::json::parse(s.env_args);
      } catch (const nlohmann::json::exception&) {
        throw CliError(a.file + ": data.env_args is not JSON");
      }
      if (env.is_object() && env.contains("env_kwargs") && env["env_kwargs"].is_object() &&
          env["env_kwargs"].contains("benches") && env["env_kwargs"]["benches"].is_object()) {
        for (const auto& [id, json] : env["env_kwargs"]["benches"].items()) {
          if (json.is_object()) benches[id] = json.dump();
        }
      }
    }
    // The whole file is checked before the store is touched: layout and
    // shapes first, then every value read once.
    formats::ImportKeys keys{a.image_key, a.joint_key};
    for (const std::string& name : s.demos) {
      Incoming in{name, reader->Check(name, keys), 0.0};
      demos.push_back(in);
    }
    for (Incoming& in : demos) {
      const formats::RobomimicDemo d = reader->Read(in.name, in.layout);
      const auto offset = NumberAttr(d.attrs, "placement_offset");
      if (offset && *offset >= -1.0 && *offset <= 1.0) {
        in.offset = *offset;
      } else if (in_mask("left", in.name) != in_mask("right", in.name)) {
        in.offset = in_mask("left", in.name) ? -1.0 : 1.0;
      } else if (given) {
        in.offset = *given;
      } else {
        throw CliError(a.file + ": " + in.name +
                       " has no placement (no placement_offset attribute, in neither mask/left "
                       "nor mask/right); give --placement left|right|OFFSET");
      }
      const std::string status = StringAttr(d.attrs, "status", "complete");
      if (!ParseDemoStatus(status) || status == "recording") {
        throw CliError(a.file + ": " + in.name + " has status '" + status +
                       "' (use complete, discarded or cut_short)");
      }
    }
  } catch (const formats::FormatError& e) {
    throw CliError(e.what());
  }
  db::Store store = db::Store::OpenForWriting(a.db);
  for (const auto& [id, json] : benches) {
    const auto stored = store.BenchJson(id);
    if (stored && *stored != json) {
      throw CliError(a.file + ": bench " + id + " differs from the bench of that id in " + a.db);
    }
  }
  for (const auto& [id, json] : benches) store.RecordBench(id, json);

  std::vector<std::int64_t> ids;
  std::int64_t frames = 0;
  const std::int64_t now = UnixMsNow();
  for (const Incoming& in : demos) {
    formats::RobomimicDemo d;
    try {
      d = reader->Read(in.name, in.layout);
    } catch (const formats::FormatError& e) {
      throw CliError(std::string(e.what()) + " (" + std::to_string(ids.size()) +
                     " demos imported before it)");
    }
    DemoInfo info;
    info.offset = in.offset;
    info.placement = PlacementLabel(in.offset);
    info.start_pose = d.joints.front();
    info.operator_name = StringAttr(d.attrs, "operator", "import");
    info.driver = StringAttr(d.attrs, "driver", "import");
    info.started_ms =
        NumberAttr(d.attrs, "started_ms") ? d.attrs["started_ms"].get<std::int64_t>() : now;
    if (d.attrs.contains("seed") && d.attrs["seed"].is_number_unsigned()) {
      info.seed = d.attrs["seed"].get<std::uint64_t>();
    }
    std::string bench = StringAttr(d.attrs, "bench");
    if (!bench.empty() && !benches.count(bench) && !store.BenchJson(bench)) bench.clear();
    info.bench = bench;
    info.config = StringAttr(d.attrs, "config", reader->summary().env_args);
    const std::string from = "imported from " + source + " data/" + in.name;
    const std::string notes = StringAttr(d.attrs, "notes");
    info.notes = notes.empty() ? from : from + "; " + notes;
    auto writer = store.BeginDemo(info, db::FlushPolicy::kBatched);
    for (std::size_t i = 0; i < d.frames.size(); ++i) {
      FrameRecord f;
      f.index = static_cast<int>(i);
      f.t_ms = static_cast<std::int64_t>(i) * kTickMs;
      f.frame = d.frames[i];
      f.joints = d.joints[i];
      if (Status st = writer->Append(f); !st) throw CliError(st.what());
    }
    DemoInfo done = info;
    done.status = *ParseDemoStatus(StringAttr(d.attrs, "status", "complete"));
    done.ended_ms = NumberAttr(d.attrs, "ended_ms")
                        ? d.attrs["ended_ms"].get<std::int64_t>()
                        : info.started_ms + static_cast<std::int64_t>(d.frames.size()) * kTickMs;
    done.achieved_hz = NumberAttr(d.attrs, "achieved_hz").value_or(1.0 / kTickSeconds);
    done.late_ticks = static_cast<int>(NumberAttr(d.attrs, "late_ticks").value_or(0));
    done.fault = StringAttr(d.attrs, "fault");
    if (Status st = writer->Finish(done); !st) throw CliError(st.what());
    ids.push_back(writer->id());
    frames += static_cast<std::int64_t>(d.frames.size());
  }
  std::printf("imported %zu demos (%lld frames) from %s as demos %lld..%lld\n", ids.size(),
              static_cast<long long>(frames), a.file.c_str(), static_cast<long long>(ids.front()),
              static_cast<long long>(ids.back()));
}

std::string Shape(const std::vector<std::uint64_t>& dims) {
  std::string s = "(";
  for (std::size_t i = 0; i < dims.size(); ++i) {
    s += (i ? ", " : "") + std::to_string(dims[i]);
  }
  return s + (dims.size() == 1 ? ",)" : ")");
}

std::string Number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void RunInfo(const DatasetArgs& a) {
  try {
    const formats::RobomimicReader reader(a.file);
    const formats::RobomimicSummary& s = reader.summary();
    std::vector<double> lengths;
    for (const std::string& d : s.demos) lengths.push_back(static_cast<double>(s.samples.at(d)));
    double sum = 0, sq = 0;
    for (double l : lengths) sum += l;
    const double mean = sum / static_cast<double>(lengths.size());
    for (double l : lengths) sq += (l - mean) * (l - mean);
    const auto [amin, amax] = reader.ActionRange();
    std::printf("total transitions: %lld\n", static_cast<long long>(sum));
    std::printf("total trajectories: %zu\n", lengths.size());
    std::printf("traj length mean: %s\n", Number(mean).c_str());
    std::printf("traj length std: %s\n",
                Number(std::sqrt(sq / static_cast<double>(lengths.size()))).c_str());
    std::printf("traj length min: %s\n",
                Number(*std::min_element(lengths.begin(), lengths.end())).c_str());
    std::printf("traj length max: %s\n",
                Number(*std::max_element(lengths.begin(), lengths.end())).c_str());
    std::printf("action min: %s\n", Number(amin).c_str());
    std::printf("action max: %s\n", Number(amax).c_str());
    if (s.total != static_cast<std::int64_t>(sum)) {
      std::printf("note: data.total says %lld\n", static_cast<long long>(s.total));
    }
    std::printf("\n==== Filter Keys ====\n");
    if (s.masks.empty()) std::printf("no filter keys\n");
    for (const auto& [key, names] : s.masks) {
      std::printf("filter key %s with %zu demos\n", key.c_str(), names.size());
    }
    std::printf("\n==== Env Meta ====\n");
    if (s.env_args.empty()) {
      std::printf("(no data.env_args)\n");
    } else {
      try {
        std::printf("%s\n", nlohmann::json::parse(s.env_args).dump(4).c_str());
      } catch (const nlohmann::json::exception&) {
        std::printf("(data.env_args is not JSON)\n");
      }
    }
    const std::string& first = s.demos.front();
    std::printf("\n==== Dataset Structure ====\n");
    std::printf("episode %s with %lld transitions\n", first.c_str(),
                static_cast<long long>(s.samples.at(first)));
    std::string group;
    for (const formats::KeyShape& k : reader.Shapes(first)) {
      const std::size_t slash = k.key.find('/');
      if (slash == std::string::npos) {
        std::printf("    key: %s with shape %s %s\n", k.key.c_str(), Shape(k.shape).c_str(),
                    k.dtype.c_str());
        continue;
      }
      if (k.key.substr(0, slash) != group) {
        group = k.key.substr(0, slash);
        std::printf("    key: %s\n", group.c_str());
      }
      std::printf("        mod %s with shape %s %s\n", k.key.substr(slash + 1).c_str(),
                  Shape(k.shape).c_str(), k.dtype.c_str());
    }
  } catch (const formats::FormatError& e) {
    throw CliError(e.what());
  }
}

}  // namespace

void AddDatasetCommands(CLI::App& app) {
  auto a = std::make_shared<DatasetArgs>();
  CLI::App* dataset =
      app.add_subcommand("dataset", "Demos as robomimic HDF5 datasets: export, import, info");
  dataset->require_subcommand(1);

  CLI::App* exp = dataset->add_subcommand(
      "export", "Write demos in robomimic's HDF5 layout (obs/wrist_rgb, obs/joint_pos, actions)");
  AddDbOption(*exp, a->db);
  exp->add_option("--demos", a->demos,
                  "SEL: complete (every complete demo), all (every demo with frames, any "
                  "status), or demo ids and ranges such as 3,5-9")
      ->default_val("complete");
  exp->add_option("--rep", a->rep,
                  "Actions: delta (a[t+1]-a[t]) or position (a[t+1]), as training builds them")
      ->default_val("delta");
  exp->add_option("--split-seed", a->split_seed,
                  "Seed of the 80/10/10 split written as mask/train, valid, test (as train's)")
      ->check(Seed());
  exp->add_option("-o,--output", a->file, "Output .hdf5 file")->required();
  exp->add_flag("--force", a->force, "Replace the file if it exists");
  exp->callback([a] { RunExport(*a); });

  CLI::App* imp = dataset->add_subcommand(
      "import", "Store the demos of a robomimic HDF5 file (64x64 RGB image, 6 joints, 6 actions)");
  AddDbOption(*imp, a->db);
  imp->add_option("file", a->file, ".hdf5 file")->required();
  imp->add_option("--placement", a->placement,
                  "left, right or an offset, for demos whose file does not say");
  imp->add_option("--image-key", a->image_key, "obs key of the (T,64,64,3) uint8 image");
  imp->add_option("--joint-key", a->joint_key, "obs key of the (T,6) joint positions, radians");
  imp->callback([a] { RunImport(*a); });

  CLI::App* info = dataset->add_subcommand(
      "info", "What robomimic's get_dataset_info.py prints: counts, lengths, keys, env metadata");
  info->add_option("file", a->file, ".hdf5 file")->required();
  info->callback([a] { RunInfo(*a); });
}

}  // namespace bc::app
