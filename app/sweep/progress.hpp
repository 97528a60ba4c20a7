#pragma once
// The progress view of one experiment call (a sweep in place or a cluster
// worker): elapsed time and ETA from the work this call did.
#include <chrono>
#include <string>
#include <vector>

#include "app/common/progress.hpp"
#include "app/sweep/experiment.hpp"
#include "db/experiment_cell.hpp"

namespace bc::app {

/// Work units for the ETA: Adam steps of training plus trials (a trial of
/// 100 policy steps costs about what one training step does).
double TrainUnits(const ExperimentConfig& c, int count);
double TrialUnits(const ExperimentConfig& c);

/// Reports ExperimentProgress through the caller's callback. The rate comes
/// from units this call did, so cells done by another run or an earlier call
/// only shorten what is left.
class ProgressView {
 public:
  /// `jobs`: cells worked on at once by this call's threads (the ETA
  /// divides by it).
  ProgressView(const ExperimentProgressFn& fn, const ExperimentConfig& config, int jobs = 1);

  ExperimentProgress& p() { return p_; }
  double Elapsed() const;
  /// Calls the callback with `phase`; clears the message after.
  void Report(const std::string& phase);
  /// The sweep's cells as the store has them: the total, and what is done.
  void SetCells(const std::vector<db::ExperimentCell>& cells);
  void StartCell(const db::ExperimentCell& cell);
  /// `units` of the current cell passed; `seconds` > 0 when this call did them.
  void Passed(double units, double seconds);
  /// While training: tp's fraction of `train_units` done in `so_far` seconds.
  void Training(const nn::TrainProgress& tp, double so_far, double train_units);
  /// Seconds left, `extra_done` units of the current cell done beyond Passed.
  double Eta(double extra_done) const;

 private:
  const ExperimentProgressFn& fn_;
  const ExperimentConfig& config_;
  int jobs_;
  std::chrono::steady_clock::time_point t0_;
  ExperimentProgress p_;
  double total_units_ = 0.0, done_units_ = 0.0;
  double work_seconds_ = 0.0, work_units_ = 0.0;  // units done by this call
};

/// The command line's view of a sweep: a finished cell's summary as its own
/// line, else one progress line (pool, training, trials) with the ETA.
void ShowExperimentProgress(const ExperimentProgress& p, ProgressLine& line);

}  // namespace bc::app
