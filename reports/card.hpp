#pragma once
// The dataset card of one experiment (`report --card`): one Markdown page a
// reader can trust without the store, in the spirit of Hugging Face dataset
// cards and robomimic's reproducibility notes. Rendered from plain data so
// it is golden-testable; app/ fills the data from the store.
#include <cstdint>
#include <string>
#include <vector>

#include "engine/records.hpp"

namespace bc::reports {

struct CardDemoCount {
  std::string placement;  ///< "left", "right", "+0.50", ...
  std::string status;     ///< complete, discarded, cut_short, recording
  int count = 0;
};

struct CardModel {
  std::int64_t id = 0;
  ActionRep rep = ActionRep::kDelta;
  int demos = 0;
  std::uint64_t seed = 0;
  int best_epoch = 0;
  int epochs = 0;                ///< epochs run (its curve's length)
  bool still_improving = false;  ///< its best epoch was its last (nn::StillImproving)
  double train_mse = 0, val_mse = 0, test_mse = 0;  ///< rad^2
  std::string weights_xxh64;                        ///< hex, over the float32 weights
  std::string code_version;
};

struct CardTrials {
  int total = 0, success = 0, failure = 0, aborted = 0, estopped = 0, running = 0;
  int demonstrated = 0, intermediate = 0;  ///< placements of the scored ones
};

struct CardData {
  std::int64_t experiment_id = 0;
  std::string name, status;
  std::string created_utc, finished_utc;  ///< "2026-12-14 23:46 UTC" or empty
  std::string reproduce;                  ///< the command line that reruns it
  std::string software;                   ///< the version writing the card
  std::vector<std::string> model_code_versions;
  std::vector<std::string> benches;  ///< ids of the pool's demos and the trials
  std::string bench_json;            ///< the experiment's bench, in full (may be empty)
  std::string calibration;           ///< how the arm was calibrated, one line
  int pool = 0;                      ///< demos in the pool
  std::vector<CardDemoCount> pool_counts;
  std::vector<CardDemoCount> other_counts;  ///< the same bench's demos outside the pool
  /// Where the pool's demos came from, one line each ("10 recorded by this
  /// station (driver sim, bench bench:1)", "demo 7: imported from f.hdf5
  /// data/demo_0"); not rendered when empty.
  std::vector<std::string> pool_sources;
  /// The simulated operators who recorded the pool and the habits they drew
  /// (sim::SummariseOperators), one line each; empty for no simulated demo.
  std::vector<std::string> operators;
  bool pool_imported = false;  ///< the pool holds imported demos: no command records them
  std::uint64_t split_seed = 0;
  int split_train = 0, split_val = 0, split_test = 0;
  HyperParams hyper;
  int min_steps = 0;
  std::vector<CardModel> models;  ///< the counted ones: one per cell
  /// Models a retrain superseded in their cell ("model 4 (delta, 8 demos,
  /// seed 0): superseded by model 6"): kept, their trials never counted.
  std::vector<std::string> superseded;
  int superseded_trials = 0;  ///< trials of superseded models (not in `trials`)
  /// Demos of the pool or its bench the operator excluded, each with why.
  std::vector<std::string> exclusions;
  /// The console's work (app/sweep/console_work.hpp): no command reruns it.
  bool console = false;
  CardTrials trials;
  /// The rules the trials were scored by (each once); empty: the operator's.
  std::vector<SuccessRule> rules;
  int trial_steps = 0;           ///< ticks of a trial, at 10 Hz
  Joints max_step{};             ///< the safety clamp's largest change of a command per tick, rad
  std::string results_markdown;  ///< the report's tables, Markdown
};

/// The card, Markdown. Deterministic: the same data gives the same bytes.
std::string RenderCard(const CardData& card);

}  // namespace bc::reports
