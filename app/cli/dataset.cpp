// `bcstation dataset export|import|info`: demos as robomimic HDF5 datasets
// (app/dataset/ holds the export and the import's checks; formats/ the file
// layout).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

#include "app/cli/cli.hpp"
#include "app/cli/flags.hpp"
#include "app/common/error.hpp"
#include "app/common/inputs.hpp"
#include "app/common/interrupt.hpp"
#include "app/common/output_file.hpp"
#include "app/common/progress.hpp"
#include "app/dataset/robomimic.hpp"
#include "formats/robomimic_hdf5.hpp"

namespace bc::app {
namespace {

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
  bool allow_copies = false;    ///< import: store demos the store holds already
  bool accept_actions = false;  ///< import: actions that disagree with the joints
};

void RunExport(const DatasetArgs& a) {
  DatasetExport request;
  request.rep = ParseRep(a.rep);
  request.demos = ParseDemoSelection(a.demos);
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
  std::printf("wrote %d demo%s (%lld frames, %s actions) to %s; %s\n", r.demos,
              r.demos == 1 ? "" : "s", static_cast<long long>(r.frames),
              std::string(ToString(request.rep)).c_str(), a.file.c_str(), r.split_note.c_str());
}

void RunImport(const DatasetArgs& a) {
  ImportRequest request{a.file,         std::nullopt,     a.image_key, a.joint_key,
                        a.allow_copies, a.accept_actions, ""};
  if (!a.placement.empty()) request.placement = ParsePlacementOffset(a.placement);
  std::unique_ptr<formats::RobomimicReader> reader;
  try {
    reader = std::make_unique<formats::RobomimicReader>(a.file);
  } catch (const formats::FormatError& e) {
    throw CliError(e.what());
  }
  request.env_args = reader->summary().env_args;
  const ImportPlan plan = CheckImport(*reader, request);

  db::Store store = db::Store::OpenForWriting(a.db);
  if (!a.allow_copies) {
    const std::map<std::uint64_t, std::int64_t> stored = store.ContentFingerprints();
    for (const ImportDemo& in : plan.demos) {
      if (const auto it = stored.find(in.fingerprint); it != stored.end()) {
        throw CliError(a.file + ": " + in.name + " holds the same frames and joints as demo " +
                       std::to_string(it->second) + " of " + a.db +
                       " (imported before, or exported from it); --allow-copies stores a copy");
      }
    }
  }
  const ImportStored done = StoreImport(store, *reader, plan, InstallInterruptFlag());
  const std::vector<std::int64_t>& ids = done.ids;
  const std::int64_t frames = done.frames;
  const std::string as =
      ids.size() == 1 ? "demo " + std::to_string(ids.front())
                      : "demos " + std::to_string(ids.front()) + ".." + std::to_string(ids.back());
  std::printf("imported %zu demo%s (%lld frames) from %s as %s\n", ids.size(),
              ids.size() == 1 ? "" : "s", static_cast<long long>(frames), a.file.c_str(),
              as.c_str());
}

std::string Shape(const std::vector<std::uint64_t>& dims) {
  std::string s = "(";
  for (std::size_t i = 0; i < dims.size(); ++i) {
    s += (i ? ", " : "") + std::to_string(dims[i]);
  }
  return s + (dims.size() == 1 ? ",)" : ")");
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
  imp->add_flag("--allow-copies", a->allow_copies,
                "Store demos whose frames and joints the store (or the file) holds already");
  imp->add_flag("--accept-actions", a->accept_actions,
                "Import although the file's actions disagree with its joints (training derives "
                "its targets from the joints)");
  imp->callback([a] { RunImport(*a); });

  CLI::App* info = dataset->add_subcommand(
      "info", "What robomimic's get_dataset_info.py prints: counts, lengths, keys, env metadata");
  info->add_option("file", a->file, ".hdf5 file")->required();
  info->callback([a] { RunInfo(*a); });
}

}  // namespace bc::app
