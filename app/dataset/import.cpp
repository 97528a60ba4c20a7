// `dataset import`: a robomimic HDF5 file checked through and through, then
// stored all or nothing (README "What protects the record" states the caps).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include "app/common/error.hpp"
#include "app/common/inputs.hpp"
#include "app/common/progress.hpp"
#include "app/dataset/robomimic.hpp"
#include "db/demo_fingerprint.hpp"
#include "engine/recorder.hpp"
#include "formats/robomimic_hdf5.hpp"

namespace bc::app {
namespace {

std::optional<double> NumberAttr(const nlohmann::json& attrs, const char* key) {
  if (!attrs.contains(key) || !attrs[key].is_number()) return std::nullopt;
  return attrs[key].get<double>();
}

/// The station's bench of a file's bench id, when the id is one the station
/// writes ("bench:<seed>" or "randomised", exactly so); nullopt for any other.
std::optional<sim::Bench> StationBench(const std::string& id) {
  try {
    const sim::Bench b = ParseBench(id);
    if (b.Id() == id) return b;
  } catch (const CliError&) {
  }
  return std::nullopt;
}

}  // namespace

ImportPlan CheckImport(const formats::RobomimicReader& reader, const ImportRequest& r) {
  ImportPlan plan;
  plan.request = r;
  const std::optional<double>& given = r.placement;
  const std::string& file = r.file;
  const auto fail = [&](const std::string& what) { throw CliError(file + ": " + what); };
  try {
    const formats::RobomimicSummary& s = reader.summary();
    const auto in_mask = [&](const char* key, const std::string& demo) {
      const auto m = s.masks.find(key);
      return m != s.masks.end() && std::count(m->second.begin(), m->second.end(), demo) > 0;
    };
    std::optional<std::string> rep;  // what the file says its actions are
    if (s.data_attrs.contains("action_rep") && s.data_attrs["action_rep"].is_string()) {
      rep = s.data_attrs["action_rep"].get<std::string>();
    }
    if (s.env_args.size() > kMaxImportText) {
      fail("data.env_args is " + std::to_string(s.env_args.size()) + " bytes, at most " +
           std::to_string(kMaxImportText));
    }
    if (!s.env_args.empty()) {
      nlohmann::json env;
      try {
        env = nlohmann::json::parse(s.env_args);
      } catch (const nlohmann::json::exception&) {
        fail("data.env_args is not JSON");
      }
      const nlohmann::json* kw = nullptr;
      if (env.is_object() && env.contains("env_kwargs") && env["env_kwargs"].is_object()) {
        kw = &env["env_kwargs"];
      }
      if (kw != nullptr && kw->contains("benches") && (*kw)["benches"].is_object()) {
        for (const auto& [id, json] : (*kw)["benches"].items()) {
          if (!json.is_object()) continue;
          // A bench id means what this station draws for it; anything else
          // the file defines gets an id of its own, never one the station owns.
          const std::optional<sim::Bench> mine = StationBench(id);
          const std::string text = json.dump();
          if (mine && nlohmann::json(*mine).dump() == text) {
            plan.benches[id] = {id, text};
          } else {
            char hex[17];
            std::snprintf(hex, sizeof hex, "%016llx",
                          static_cast<unsigned long long>(db::FrameChecksum(
                              {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()})));
            plan.benches[id] = {std::string("imported:") + hex, text};
          }
        }
      }
      if (!rep && kw != nullptr && kw->contains("action_rep") && (*kw)["action_rep"].is_string()) {
        rep = (*kw)["action_rep"].get<std::string>();
      }
    }
    if (rep && !ParseActionRep(*rep)) fail("action_rep '" + *rep + "': need delta or position");
    const formats::ImportKeys keys{r.image_key, r.joint_key};
    std::int64_t steps = 0;
    for (const std::string& name : s.demos) {
      plan.demos.push_back({name, reader.Check(name, keys), 0.0, 0, {}});
      steps += plan.demos.back().layout.samples;
    }
    // Every value read once, a block of steps at a time: the attributes
    // through the checks the command line's flags get, the joints within
    // the arm's limits plus a margin, the actions against the joints.
    struct Disagreement {
      std::string demo;
      int step = -1;
      double size = 0.0;
    };
    std::map<ActionRep, Disagreement> first;  // the first step over the tolerance, per rep
    std::set<std::uint64_t> prints;
    for (ImportDemo& in : plan.demos) {
      const formats::RobomimicDemo meta = reader.ReadMeta(in.name);
      const auto offset = NumberAttr(meta.attrs, "placement_offset");
      if (offset) {
        if (!(*offset >= -1.0 && *offset <= 1.0)) {
          fail(in.name + " placement_offset " + std::to_string(*offset) + " is out of range -1..1");
        }
        in.offset = *offset;
      } else if (in_mask("left", in.name) != in_mask("right", in.name)) {
        in.offset = in_mask("left", in.name) ? -1.0 : 1.0;
      } else if (given) {
        in.offset = *given;
      } else {
        fail(in.name +
             " has no placement (no placement_offset attribute, in neither mask/left nor "
             "mask/right); give --placement left|right|OFFSET");
      }
      (void)ImportedInfo(plan, in, meta, 0);  // every attribute checked now
      db::DemoFingerprint print;
      Joints prev{};
      Joints prev_action{};
      reader.ForEachStep(in.name, in.layout, [&](const formats::RobomimicStep& st) {
        for (int k = 0; k < kJointCount; ++k) {
          const double lo = kAl5dLimits.lo[k] - kImportJointMargin;
          const double hi = kAl5dLimits.hi[k] + kImportJointMargin;
          if (!(st.joints[k] >= lo && st.joints[k] <= hi)) {
            fail(in.name + "/obs/" + in.layout.joint_key + " step " + std::to_string(st.index) +
                 " " + std::string(kJointNames[k]) + " " + Number(st.joints[k]) +
                 " rad is outside the arm's limits " + Number(lo) + ".." + Number(hi) +
                 " (limits plus " + Number(kImportJointMargin) + " rad)");
          }
        }
        if (st.index > 0) {
          for (const ActionRep rp : {ActionRep::kDelta, ActionRep::kPosition}) {
            double worst = 0.0;
            for (int k = 0; k < kJointCount; ++k) {
              const double target = rp == ActionRep::kDelta ? st.joints[k] - prev[k] : st.joints[k];
              worst = std::max(worst, std::abs(prev_action[k] - target));
            }
            Disagreement& d = first[rp];
            if (worst > kActionTolerance && d.step < 0) d = {in.name, st.index - 1, worst};
          }
        }
        if (st.index == 0) in.start = st.joints;
        prev = st.joints;
        prev_action = st.action;
        print.Add(db::FrameChecksum(st.frame->rgb), st.joints);
      });
      in.fingerprint = print.Value();
      if (!r.allow_copies && !prints.insert(in.fingerprint).second) {
        fail(in.name +
             " holds the same frames and joints as an earlier demo of the file; "
             "--allow-copies stores copies");
      }
    }
    if (!r.accept_actions) {
      // As stated by the file; a file that does not say must fit one of them.
      std::vector<ActionRep> candidates = {ActionRep::kDelta, ActionRep::kPosition};
      if (rep) candidates = {*ParseActionRep(*rep)};
      bool fits = false;
      for (const ActionRep rp : candidates) fits = fits || first[rp].step < 0;
      if (!fits) {
        const ActionRep rp = candidates.front();
        const Disagreement& d = first[rp];
        fail(d.demo + "/actions disagree with the joints at step " + std::to_string(d.step) +
             " by " + Number(d.size) + " rad (" + std::string(ToString(rp)) +
             (rp == ActionRep::kDelta ? ": actions[t] = joints[t+1] - joints[t]"
                                      : ": actions[t] = joints[t+1]") +
             (rep ? "" : ", nor as the other representation") +
             "); --accept-actions imports it anyway");
      }
    }
    plan.steps = steps;
  } catch (const formats::FormatError& e) {
    throw CliError(e.what());
  }
  return plan;
}

DemoInfo ImportedInfo(const ImportPlan& plan, const ImportDemo& in,
                      const formats::RobomimicDemo& meta, std::int64_t now) {
  const std::string& file = plan.request.file;
  const nlohmann::json& a = meta.attrs;
  const auto bad = [&](const char* key, const std::string& why) {
    // JSON prints NaN and infinity as null: say what the file holds.
    const nlohmann::json& v = a[key];
    const bool finite = !v.is_number_float() || std::isfinite(v.get<double>());
    const std::string value = finite ? v.dump().substr(0, 40) : "NaN or infinite";
    return CliError(file + ": " + in.name + " " + key + " " + value + " " + why);
  };
  const auto text = [&](const char* key, const std::string& otherwise) {
    if (!a.contains(key)) return otherwise;
    if (!a[key].is_string()) throw bad(key, "is not a string");
    const std::string v = a[key].get<std::string>();
    if (v.size() > kMaxImportText) {
      throw bad(key, "is " + std::to_string(v.size()) + " bytes, at most " +
                         std::to_string(kMaxImportText));
    }
    return v;
  };
  // Whole numbers in [lo, hi], as the command line's flags take them.
  const auto whole = [&](const char* key, std::int64_t lo, std::int64_t hi,
                         std::int64_t otherwise) -> std::int64_t {
    if (!a.contains(key)) return otherwise;
    const nlohmann::json& v = a[key];
    const std::string range = "is out of range " + std::to_string(lo) + ".." + std::to_string(hi);
    if (v.is_number_unsigned()) {
      if (v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi)) throw bad(key, range);
      return v.get<std::int64_t>();
    }
    if (v.is_number_integer()) {
      if (v.get<std::int64_t>() < lo || v.get<std::int64_t>() > hi) throw bad(key, range);
      return v.get<std::int64_t>();
    }
    if (v.is_number_float()) {
      const double x = v.get<double>();
      if (!(x >= static_cast<double>(lo) && x <= static_cast<double>(hi)) || x != std::floor(x)) {
        throw bad(key,
                  "is not a whole number in " + std::to_string(lo) + ".." + std::to_string(hi));
      }
      return static_cast<std::int64_t>(x);
    }
    throw bad(key, "is not a number");
  };
  const std::int64_t steps = in.layout.samples;
  DemoInfo info;
  info.imported = true;
  info.offset = in.offset;
  info.placement = PlacementLabel(in.offset);
  info.start_pose = in.start;
  info.operator_name = text("operator", "import");
  info.source = kSourceFile;  // never from the file's attributes
  info.driver = text("driver", "import");
  info.started_ms = whole("started_ms", 0, kMaxImportUnixMs, now);
  info.ended_ms = whole("ended_ms", info.started_ms, kMaxImportUnixMs,
                        std::min(kMaxImportUnixMs, info.started_ms + steps * kTickMs));
  info.late_ticks = static_cast<int>(whole("late_ticks", 0, steps, 0));
  if (a.contains("seed")) {
    const nlohmann::json& v = a["seed"];
    if (v.is_number_unsigned()) {
      info.seed = v.get<std::uint64_t>();
    } else if (v.is_number_integer() && v.get<std::int64_t>() >= 0) {
      info.seed = static_cast<std::uint64_t>(v.get<std::int64_t>());
    } else {
      throw bad("seed", "is not a seed (a whole number in [0, 18446744073709551615])");
    }
  }
  info.achieved_hz = 1.0 / kTickSeconds;
  if (a.contains("achieved_hz")) {
    const auto hz = NumberAttr(a, "achieved_hz");
    if (!hz || !(*hz >= 0.0 && *hz <= kMaxImportHz)) {
      throw bad("achieved_hz", "is out of range 0.." + Number(kMaxImportHz));
    }
    info.achieved_hz = *hz;
  }
  const std::string status = text("status", "complete");
  const auto parsed = ParseDemoStatus(status);
  if (!parsed || *parsed == DemoStatus::kRecording) {
    throw CliError(file + ": " + in.name + " has status '" + status.substr(0, 40) +
                   "' (use complete, discarded or cut_short)");
  }
  info.status = *parsed;
  std::string bench = text("bench", "");
  if (const auto b = plan.benches.find(bench); b != plan.benches.end()) {
    bench = b->second.first;
  } else {
    // An id the file does not define: the station's, or none.
    if (!StationBench(bench)) bench.clear();
  }
  info.bench = bench;
  info.config = text("config", plan.request.env_args);
  info.fault = text("fault", "");
  const std::string from =
      "imported from " + std::filesystem::path(file).filename().string() + " data/" + in.name;
  const std::string notes = text("notes", "");
  info.notes = notes.empty() ? from : from + "; " + notes;
  return info;
}

ImportStored StoreImport(db::Store& store, const formats::RobomimicReader& reader,
                         const ImportPlan& plan, const std::atomic<bool>& stop) {
  ImportStored out;
  const std::int64_t now = UnixMsNow();
  try {
    // All or nothing: an interrupt, a full disk or a file that changed
    // under us rolls every demo back.
    store.AllOrNothing([&] {
      std::set<std::string> recorded;
      for (const auto& [file_id, bench] : plan.benches) {
        if (recorded.insert(bench.first).second) store.RecordBench(bench.first, bench.second);
      }
      for (const ImportDemo& in : plan.demos) {
        formats::RobomimicDemo meta;
        try {
          meta = reader.ReadMeta(in.name);
        } catch (const formats::FormatError& e) {
          throw CliError(e.what());
        }
        DemoInfo info = ImportedInfo(plan, in, meta, now);
        const std::string bench = info.bench;
        if (!bench.empty() && !recorded.count(bench)) {
          store.RecordBench(bench, nlohmann::json(*StationBench(bench)).dump());
          recorded.insert(bench);
        }
        const DemoInfo done = info;
        auto writer = store.BeginDemo(info, db::FlushPolicy::kBatched);
        try {
          reader.ForEachStep(in.name, in.layout, [&](const formats::RobomimicStep& st) {
            if (stop.load()) throw CliError("interrupted");
            FrameRecord f;
            f.index = st.index;
            f.t_ms = static_cast<std::int64_t>(st.index) * kTickMs;
            f.frame = *st.frame;
            f.joints = st.joints;
            if (Status s = writer->Append(f); !s) throw CliError(s.what());
          });
        } catch (const formats::FormatError& e) {
          throw CliError(e.what());
        }
        if (Status s = writer->Finish(done); !s) throw CliError(s.what());
        out.ids.push_back(writer->id());
        out.frames += in.layout.samples;
      }
      if (stop.load()) throw CliError("interrupted");
    });
  } catch (const std::exception& e) {
    throw CliError(std::string(e.what()) + "; nothing imported, " + store.path() + " is as it was");
  }
  return out;
}

}  // namespace bc::app
