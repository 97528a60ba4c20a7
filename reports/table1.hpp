#pragma once
// The paper's Table I and the generalisation table, computed from stored
// records (models and trials). No SQL here: the caller loads the records.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "engine/records.hpp"

namespace bc::reports {

/// Everything a report is built from.
struct ReportData {
  std::string title;                ///< e.g. "experiment 3 (sim, seeds 0)"
  std::vector<ModelRecord> models;  ///< weights not needed
  std::vector<TrialInfo> trials;
  /// Per trial id: the plant's horizontal offset from the image centre at the
  /// last step, pixels (sim ground truth); absent on hardware.
  std::map<std::int64_t, double> final_centre_dx;
};

/// k successes out of n trials with a Wilson score 95% interval.
struct SuccessCount {
  int successes = 0;
  int trials = 0;
  double WilsonLow() const;
  double WilsonHigh() const;
};

/// One representation's cell of a Table I row. MSE in radians^2, averaged
/// over the models (seeds) of the cell; absent when the cell has no model.
struct Table1Cell {
  int models = 0;
  std::optional<double> train_mse, test_mse;
  SuccessCount success;  ///< trials at the demonstrated placements (left/right)
};

struct Table1Row {
  int demo_count = 0;
  Table1Cell delta, position;
};

/// Rows by ascending demo count; a model's demo count is its training-set size.
std::vector<Table1Row> BuildTable1(const ReportData& data);

/// Success at placements never demonstrated (|offset| < 1).
struct GeneralisationCell {
  SuccessCount success;
  std::optional<double> mean_abs_final_dx;  ///< pixels, where ground truth exists
};
struct GeneralisationRow {
  int demo_count = 0;
  double offset = 0.0;
  GeneralisationCell delta, position;
};
std::vector<GeneralisationRow> BuildGeneralisation(const ReportData& data);

/// A model's number of training demos.
int DemoCount(const ModelRecord& m);

}  // namespace bc::reports
