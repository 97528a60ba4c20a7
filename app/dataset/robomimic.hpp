#pragma once
// Demos of the store as a robomimic HDF5 dataset, and such a dataset's demos
// into the store (export.cpp, import.cpp; the file layout is
// formats/robomimic_hdf5.hpp). Shared by `dataset export|import` and `bench`.
#include <atomic>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/common/inputs.hpp"
#include "db/store.hpp"
#include "engine/records.hpp"
#include "formats/robomimic_hdf5.hpp"

namespace bc::app {

struct DatasetExport {
  DemoSelection demos = DemoSelection::Complete();
  ActionRep rep = ActionRep::kDelta;
  std::uint64_t split_seed = 0;  ///< of mask/train, valid, test (as `train --split-seed`)
};

struct DatasetExported {
  int demos = 0;
  std::int64_t frames = 0;
  std::string split_note;  ///< "split seed 0: 64 train, 8 valid, 8 test" or why there is none
};

/// `dataset import` (README "What protects the record" states the caps).
inline constexpr double kImportJointMargin = 0.2;  ///< rad beyond kAl5dLimits a joint may read
inline constexpr double kActionTolerance = 1e-5;   ///< rad between an action and its joints
inline constexpr std::size_t kMaxImportText = 256 * 1024;        ///< a stored text (config, notes)
inline constexpr std::int64_t kMaxImportUnixMs = 4102444800000;  ///< 2100-01-01
inline constexpr double kMaxImportHz = 1000.0;

struct ImportRequest {
  std::string file;
  std::optional<double> placement;  ///< for demos whose file does not say (none: it must)
  std::string image_key, joint_key;
  bool allow_copies = false;
  bool accept_actions = false;
  std::string env_args;  ///< the file's, a demo's config when it has none
};

struct ImportDemo {
  std::string name;  ///< demo_N
  formats::DemoLayout layout;
  double offset = 0.0;
  std::uint64_t fingerprint = 0;  ///< db/demo_fingerprint.hpp
  Joints start{};                 ///< the first step's joints: the demo's start pose
};

/// A file checked through and through, ready to store.
struct ImportPlan {
  ImportRequest request;
  std::vector<ImportDemo> demos;
  /// The file's bench id -> (the id stored, its JSON): the station's id when
  /// the file's bench is what the station draws for it, else "imported:<hash>".
  std::map<std::string, std::pair<std::string, std::string>> benches;
  std::int64_t steps = 0;
};

/// Reads and checks every demo of the file, streaming its steps (memory:
/// one block): layout and caps (formats/robomimic_hdf5.hpp), every
/// attribute's type and range, joints within kAl5dLimits +-
/// kImportJointMargin, actions against the joints (delta or position, as
/// the file says; either when it does not), copies within the file. Touches
/// no store. CliError with one line naming demo, field and value.
ImportPlan CheckImport(const formats::RobomimicReader& reader, const ImportRequest& request);

/// The demo row `in` is stored as (origin imported); CliError on a value
/// out of range. `now` stands in for a missing started_ms.
DemoInfo ImportedInfo(const ImportPlan& plan, const ImportDemo& in,
                      const formats::RobomimicDemo& meta, std::int64_t now);

/// Writes the selected demos to `path` (created or truncated: callers pass a
/// temporary or scratch file). Throws CliError with one line.
DatasetExported ExportDataset(const db::Store& store, const DatasetExport& request,
                              const std::string& path);

/// What StoreImport stored: the new demos' ids and their frames.
struct ImportStored {
  std::vector<std::int64_t> ids;
  std::int64_t frames = 0;
};

/// Stores a checked plan's benches and demos all or nothing: an interrupt
/// (`stop`), a full disk or a file that changed since the check rolls every
/// demo back (CliError saying the store is as it was).
ImportStored StoreImport(db::Store& store, const formats::RobomimicReader& reader,
                         const ImportPlan& plan, const std::atomic<bool>& stop);

}  // namespace bc::app
