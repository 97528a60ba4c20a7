#pragma once
// Training a model from stored demos, for the command line, the console and
// the sweep: the split, the draw of N training demos, training and storing
// the model with its provenance.
// Errors a user can fix throw CliError with one line; nothing is stored by a
// call that throws before its first write.
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "engine/nn/split.hpp"
#include "engine/nn/trainer.hpp"
#include "engine/records.hpp"

namespace bc::app {

struct TrainRequest {
  ActionRep rep = ActionRep::kDelta;
  int demos = 8;                 ///< training-set size N
  std::uint64_t seed = 0;        ///< model initialisation and batch order
  std::uint64_t split_seed = 0;  ///< the 80/10/10 split and the nested draw of N
  int epochs = 100;              ///< the most (nn::TrainLength)
  int patience = 10;             ///< epochs without a 0.5% val gain before stopping; 0: every epoch
  int min_steps = 300;
  std::string driver;  ///< use demos of this driver only; empty: the only one present
  /// Split only these demos (an experiment's pool); empty: every complete demo.
  std::vector<std::int64_t> demo_ids;
  std::optional<std::int64_t> experiment_id;
  bool iid_batches = false;  ///< the frame-sharing speed trick off (comparison)
  /// The claimed experiment cell the model is trained for (stored as that
  /// cell's one model; StoreError when the claim was taken over). May be null.
  const db::CellClaim* cell = nullptr;
  /// Stored as the one model of its cell in experiment_id, work the operator
  /// does by hand: a model the cell held is superseded (Store::InsertCellModel).
  bool supersede = false;
  /// The store the demos and their frames are read from (a cluster worker's
  /// main store, opened read-only); null: the store the model goes into.
  const db::Store* demo_store = nullptr;
  int threads = 2;  ///< training threads; the weights are the same for any count
  /// Training threads behind every normal thread (nn::TrainOptions::background),
  /// for training beside a recording or a trial; the weights do not change.
  bool background = false;
};

struct TrainedModel {
  std::int64_t id = 0;
  std::optional<std::int64_t> superseded;  ///< the cell's earlier model (supersede)
  ModelRecord record;
};

/// The demos a request trains on: the split of the eligible `listed` demos
/// (complete, 2 frames or more, of the pool and driver asked for; without a
/// pool, not excluded: an experiment's pool is fixed when it starts) and the
/// N drawn for training. `where` names the store in a refusal (CliError).
struct TrainingDemos {
  nn::DemoSplit split;
  std::vector<std::int64_t> train;
};
TrainingDemos ChooseTrainingDemos(const std::vector<DemoInfo>& listed, const TrainRequest& request,
                                  const std::string& where);

/// Splits the store's complete demos, draws N training demos, trains, stores
/// the model (with its split and provenance) and returns it.
TrainedModel TrainAndStore(db::Store& store, const TrainRequest& request,
                           const nn::ProgressFn& progress = {},
                           const std::atomic<bool>* cancel = nullptr);

/// Loads demos as the trainer sees them.
std::vector<nn::DemoData> LoadDemoData(const db::Store& store,
                                       const std::vector<std::int64_t>& ids);

}  // namespace bc::app
