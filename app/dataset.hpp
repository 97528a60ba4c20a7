#pragma once
// Demos of the store as a robomimic HDF5 dataset (cmd_dataset.cpp; the file
// layout is formats/robomimic_hdf5.hpp). Shared by `dataset export` and
// `bench`.
#include <cstdint>
#include <string>

#include "db/store.hpp"
#include "engine/records.hpp"

namespace bc::app {

struct DatasetExport {
  /// "complete" (every complete demo), "all" (every demo with frames) or
  /// ids and ranges "3,5-9".
  std::string demos = "complete";
  ActionRep rep = ActionRep::kDelta;
  std::uint64_t split_seed = 0;  ///< of mask/train, valid, test (as `train --split-seed`)
};

struct DatasetExported {
  int demos = 0;
  std::int64_t frames = 0;
  std::string split_note;  ///< "split seed 0: 64 train, 8 valid, 8 test" or why there is none
};

/// Writes the selected demos to `path` (created or truncated: callers pass a
/// temporary or scratch file). Throws CliError with one line.
DatasetExported ExportDataset(const db::Store& store, const DatasetExport& request,
                              const std::string& path);

}  // namespace bc::app
