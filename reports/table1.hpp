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

/// A training demo's placement and end configuration.
struct DemoEnd {
  double offset = 0.0;          ///< -1 left .. +1 right
  double final_base_rad = 0.0;  ///< base angle of its last frame
};

/// Everything a report is built from.
struct ReportData {
  std::string title;                ///< e.g. "experiment 3 (sim, seeds 0)"
  std::vector<ModelRecord> models;  ///< weights not needed
  std::vector<TrialInfo> trials;
  /// Per trial id: the plant's horizontal offset from the image centre at the
  /// last step, pixels (sim ground truth); absent on hardware.
  std::map<std::int64_t, double> final_centre_dx;
  /// The models' training demos by id (for where a trial ends relative to
  /// the demonstrated configurations).
  std::map<std::int64_t, DemoEnd> demo_ends;
  /// Per trial id: its outcome scored again under each tolerance of the
  /// sensitivity grid (RescoreOverGrid), for BuildRuleSensitivity. The
  /// outcomes, not the steps, so a sweep's report holds a few bytes a trial.
  std::map<std::int64_t, std::vector<TrialOutcome>> rescored;
};

/// k successes out of n trials with a Wilson score 95% interval. Only
/// scored trials (success, failure) count in k/n; aborted and e-stopped ones
/// are kept beside it, and running ones are ignored. Every count of trials
/// goes through Add, so no table or screen can classify an outcome its own way.
struct SuccessCount {
  int successes = 0;
  int trials = 0;
  int aborted = 0;
  int estopped = 0;
  void Add(TrialOutcome o);
  double WilsonLow() const;
  double WilsonHigh() const;
  /// "2 aborted, 1 e-stopped" (empty when nothing was left out).
  std::string Excluded() const;
};

/// One representation's cell of a Table I row. MSE in radians^2, averaged
/// over the models (seeds) of the cell; absent when the cell has no model.
struct Table1Cell {
  int models = 0;
  std::optional<double> train_mse, test_mse;
  SuccessCount success;  ///< trials at the demonstrated placements (left/right)
  /// 95% interval of the success rate over training runs and trials
  /// (RunsAndTrialsInterval of its models' k/n); absent without scored trials.
  std::optional<double> low, high;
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

/// How the scored trials of one representation moved (engine/behaviour.hpp),
/// averaged over those with metrics. Absent values: no such trial.
struct BehaviourCell {
  int trials = 0;                          ///< scored trials with metrics
  int centred = 0;                         ///< of them, the plant was centred at some step
  std::optional<double> time_to_centre_s;  ///< mean over the centred ones
  std::optional<double> base_path_rad, max_base_step_rad, overshoots;
  /// Where the trials ended between the model's demonstrated end
  /// configurations: 0 at the left demos' mean final base, 1 at the right's.
  std::optional<double> between;
  /// Share of trials ending within kNearDemonstrated of 0 or 1.
  std::optional<double> near_demonstrated;
};
inline constexpr double kNearDemonstrated = 0.2;
struct BehaviourRow {
  int demo_count = 0;
  std::optional<double> offset;  ///< an intermediate placement; empty: left and right
  BehaviourCell delta, position;
};
/// Per demo count: the demonstrated placements, then each intermediate one.
/// Only rows with measured trials.
std::vector<BehaviourRow> BuildBehaviour(const ReportData& data);

/// Why the scored trials at one demonstrated placement failed, and what the
/// success rule measured at their first closures (engine/trial_rules.hpp).
struct ReasonCell {
  SuccessCount success;
  int not_centred = 0, not_settled = 0, no_closure = 0, repeated = 0, fault = 0;
  /// Stored before schema 8 and not split by its migration (steps lost).
  int early_closure = 0;
  /// Over the trials with a closure the rule measured: the plant's offset
  /// from the image centre at the closure (medians, px; signed, + right and
  /// + down) and the largest single-tick joint move in the settle
  /// window (median and largest, rad), and how many of those moves were the
  /// base's (a window with no move at all counts for no joint).
  int measured = 0;
  std::optional<double> median_dx_px, median_dy_px, median_settle_rad, max_settle_rad;
  int base_largest = 0;
};
struct ReasonRow {
  int demo_count = 0;
  ActionRep rep = ActionRep::kDelta;
  double offset = -1.0;  ///< -1 left, +1 right
  ReasonCell cell;
};
/// Per demo count, representation and demonstrated placement (left, right),
/// rows with scored trials only.
std::vector<ReasonRow> BuildReasons(const ReportData& data);

/// Success at the demonstrated placements when the stored trials are scored
/// again with other tolerances (the rule's code on the stored steps): per
/// demo count, representation and centring tolerance, k/n at each settle
/// threshold. Trials a fault ended stay failures; aborted and e-stopped
/// ones stay uncounted.
inline constexpr double kSensitivitySettleRad[] = {0.01, 0.02, 0.03, 0.05, 0.10, 0.15};
inline constexpr double kSensitivityCentrePx[] = {3.0, 5.0, 7.0, 10.0};
struct RuleRow {
  int demo_count = 0;
  ActionRep rep = ActionRep::kDelta;
  double centre_px = 0.0;
  /// One per kSensitivitySettleRad, then one with no settle requirement.
  std::vector<SuccessCount> by_settle;
};
std::vector<RuleRow> BuildRuleSensitivity(const ReportData& data);
/// A trial's outcome under each tolerance of the grid, centring tolerance
/// major: index c * (settles + 1) + k, the last k without a settle
/// requirement. The trial's stored rule otherwise (the default when none).
std::vector<TrialOutcome> RescoreOverGrid(const TrialInfo& t, const std::vector<TrialStep>& steps);

/// The rules the automatically scored trials were judged by, each once, in
/// the order first met.
std::vector<SuccessRule> RulesOf(const ReportData& data);

/// Mean and sample standard deviation of values over model seeds (sd
/// absent below two values).
struct Spread {
  int n = 0;
  std::optional<double> mean, sd, min, max;
};
Spread SpreadOf(const std::vector<double>& values);

/// A Table I cell summarised over its model seeds: each seed's MSE and its
/// own success rate at the demonstrated placements (seeds without scored
/// trials are left out of the rate).
struct SeedCell {
  int seeds = 0;
  Spread train_mse, test_mse, success_rate;
  int still_improving = 0;  ///< models whose best epoch was their last (StillImproving)
  SuccessCount pooled;      ///< every seed's trials at the demonstrated placements
  /// 95% interval of the cell's success rate over training runs and trials
  /// (ClusterBootstrap), widened to the pooled Wilson interval where that is
  /// wider (no success or no failure anywhere); absent without scored trials.
  std::optional<double> low, high;
};

/// A 95% interval for the success rate of a cell whose trials come from a
/// few training runs: a two-stage (cluster) bootstrap. Each replicate draws
/// as many models as there are, with replacement, then each drawn model's n
/// trials with replacement from its own k/n, and takes the pooled rate; the
/// interval is the 2.5th and 97.5th percentiles of kBootstrapReplicates
/// replicates from a fixed seed (the same data gives the same interval). It
/// is wider than the pooled binomial's whenever the runs disagree, which the
/// pooled k/n hides. Per model (k, n); models without trials are ignored.
inline constexpr int kBootstrapReplicates = 4000;
struct RateInterval {
  double low = 0.0, high = 1.0;
};
std::optional<RateInterval> ClusterBootstrap(const std::vector<std::pair<int, int>>& per_model);
/// ClusterBootstrap over the models' (k, n), never narrower than the pooled
/// trials' Wilson interval (with no success, or no failure, in any run there
/// is nothing to redraw). Empty without scored trials.
std::optional<RateInterval> RunsAndTrialsInterval(const std::vector<std::pair<int, int>>& per_model,
                                                  const SuccessCount& pooled);
struct SeedRow {
  int demo_count = 0;
  SeedCell delta, position;
};
std::vector<SeedRow> BuildSeedSummary(const ReportData& data);

/// One row of the paper's Table I (its Sec. IV), as published: MSE x1e-3 in
/// joint-position space and success k/5. A reference to compare with, never
/// a result of this station.
struct PaperRow {
  int demo_count;
  double delta_train, delta_test;
  int delta_successes;
  double position_train, position_test;
  int position_successes;
  int trials;
};
inline constexpr PaperRow kPaperTable1[] = {
    {2, 5.16, 6.22, 0, 17.13, 157.48, 0, 5}, {4, 5.23, 6.15, 5, 13.23, 189.08, 0, 5},
    {8, 5.69, 6.08, 5, 9.73, 93.28, 5, 5},   {16, 5.65, 5.91, 5, 12.84, 30.52, 5, 5},
    {32, 5.08, 5.60, 5, 9.20, 16.57, 5, 5},  {64, 5.36, 5.54, 5, 8.71, 12.80, 5, 5},
};
/// The paper's row for a demo count, if it has one.
const PaperRow* PaperRowFor(int demo_count);
/// Two-sided p-value of Fisher's exact test that k1/n1 and k2/n2 come from
/// one success rate (small samples: the paper has 5 trials per cell).
double FisherExactP(int k1, int n1, int k2, int n2);
/// Fisher's exact p of a measured success count against the paper's k/n;
/// empty without measured trials.
std::optional<double> PaperP(const SuccessCount& measured, int paper_successes, int paper_trials);
/// What the comparison can resolve: the smallest difference between a
/// paper's k'/paper_trials (k' = 0..paper_trials) and the measured rate that
/// Fisher's exact test would reject at the 5% level, given the measured
/// count. Empty when no k' would be rejected (the comparison resolves
/// nothing) or without measured trials. With 5 paper trials against 60 here
/// it is rarely below 0.3.
std::optional<double> SmallestRejectedDifference(const SuccessCount& measured, int paper_trials);

/// One arm of the bench x operator ablation: one sweep's Table I, with the
/// bench it ran on and the simulated operator who recorded its pool.
struct AblationArm {
  std::int64_t experiment_id = 0;
  std::string bench;     ///< "bench:1", "randomised"
  std::string op;        ///< "human-like", "scripted"
  std::string status;    ///< the experiment's ("complete", "running", ...)
  int seeds = 0;         ///< model seeds per cell
  std::vector<Table1Row> rows;
};

/// A model's number of training demos.
int DemoCount(const ModelRecord& m);

}  // namespace bc::reports
