#pragma once
// Records checked against what can be derived again: `db merge` refuses a
// shard whose records disagree, `db check` reports a store's. One routine
// serves both (Store::VerifyExperiments, db/record_check.cpp), so a merge
// never lets in what check would call a problem.
//
// What is derived again:
// - every scored trial's outcome, reason and closures from its stored steps
//   with the success rule (engine/trial_rules.hpp), and its behaviour
//   metrics (engine/behaviour.hpp);
// - per cell of an experiment: one model, of the cell's representation,
//   seed and demo count; with the experiment's settings (ExperimentRules) its
//   hyper-parameters, split seed and demos, and exactly one scored trial per
//   planned scene (offset and seed), each on the experiment's bench;
// - where the pool's frames are at hand, the model's train, val and test
//   MSEs from its weights, within kMseRelTolerance;
// - the schema: the tables, columns and indexes the station makes, no more
//   and no fewer (a dropped unique index would let two cells share a model).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "db/experiment_cell.hpp"
#include "engine/records.hpp"

namespace bc::db {

class Connection;

/// One trial scene of a cell's plan.
struct PlannedTrial {
  double offset = 0.0;  ///< PlacementLabel's offset, -1 left .. +1 right
  std::uint64_t seed = 0;
};

/// What an experiment's settings require of one of its cells' records.
struct CellPlan {
  std::vector<PlannedTrial> trials;  ///< every scene once
  std::string bench;                 ///< the bench every trial runs on
  std::string driver;                ///< every trial's driver ("sim")
  int steps = 0;                     ///< steps of a trial that ran to its end
  HyperParams hyper;                 ///< the model's, seed included
  std::uint64_t split_seed = 0;
  /// The model's demos; empty when the pool's frames are not in the store
  /// the plan was made from (a shard), which cannot tell.
  std::optional<std::vector<std::int64_t>> train, val, test;
};

/// Reads an experiment's settings. Their format belongs to the sweep
/// (app/sweep/rules.hpp), which implements this; db only asks.
class ExperimentRules {
 public:
  virtual ~ExperimentRules() = default;
  /// The plan of `cell` of `experiment`. `demos`: the rows of the store
  /// that holds the pool's frames, or null when no store at hand does.
  /// Throws (any std::exception, one line) when the settings are malformed;
  /// empty for an experiment without a plan (the console's work, its cells
  /// added as the operator trains).
  virtual std::optional<CellPlan> Plan(const ExperimentRecord& experiment, const ExperimentCell& cell,
                        const std::vector<DemoInfo>* demos) const = 0;
};

/// Largest relative difference between a stored MSE and the one its weights
/// give on the same frames. The same code on the same machine reproduces it
/// bit for bit; another CPU's float rounding stays orders of magnitude
/// below this, and the tables print three significant digits.
inline constexpr double kMseRelTolerance = 1e-4;

/// What a problem found is handed to: check lists it, a merge refuses.
using ProblemFn = std::function<void(const std::string&)>;

/// A scored or stopped trial whose stored outcome, reason, closures or
/// behaviour differ from a re-score of `steps`: the difference in one line
/// ("stored success, its steps score failure (no_closure)"), else empty.
std::optional<std::string> RescoreProblem(const TrialInfo& trial,
                                          const std::vector<TrialStep>& steps);

/// Every difference between `db`'s schema and the one the station makes
/// (the migrations of db/schema.cpp), each one line; empty when they match.
std::vector<std::string> SchemaDifferences(Connection& db);

/// "1st", "2nd", "3rd", "4th", ..., "11th", "12th", "21st".
std::string Ordinal(int n);

}  // namespace bc::db
