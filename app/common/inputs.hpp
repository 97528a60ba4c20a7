#pragma once
// What a user types that the station reads as a value: a bench, a placement,
// a representation, a set of demos. Each is parsed once, where it enters (a
// flag, a console field, a stored sweep's settings, a dataset's attributes),
// into the type every function below takes; nothing below the edge parses
// text again. A refusal is a CliError of one line naming the text and what
// would do.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "drivers/sim/bench.hpp"
#include "engine/records.hpp"

namespace bc::app {

/// `--bench`: "randomised" or "bench:SEED" (or a bare SEED).
sim::Bench ParseBench(const std::string& text);

/// `--rep`: "delta" or "position".
ActionRep ParseRep(const std::string& text);

/// Where the plant goes for each of a series of demos or trials: one offset
/// in [-1, 1] (left -1, right +1) for all, or alternating left, right, left...
class PlacementPlan {
 public:
  static PlacementPlan Alternate() { return PlacementPlan(true, 0.0); }
  static PlacementPlan At(double offset) { return PlacementPlan(false, offset); }
  double OffsetFor(int index) const;
  bool alternate() const { return alternate_; }

 private:
  PlacementPlan(bool alternate, double offset) : alternate_(alternate), offset_(offset) {}
  bool alternate_;
  double offset_;
};

/// `--placement` of a series: "left", "right", "alternate" or an offset in [-1, 1].
PlacementPlan ParsePlacementPlan(const std::string& text);
/// `--placement` of one demo: "left", "right" or an offset in [-1, 1].
double ParsePlacementOffset(const std::string& text);

/// `--demos` of an export: every complete demo, every demo with frames, or
/// the listed ids.
struct DemoSelection {
  enum class Kind { kComplete, kAll, kIds };
  Kind kind = Kind::kComplete;
  std::vector<std::pair<std::int64_t, std::int64_t>> ranges;  ///< kIds: [lo, hi] each
  std::string text;                                           ///< as typed, for messages

  static DemoSelection Complete() { return {}; }
};
/// "complete", "all" or ids and ranges "3,5-9" (a range spans at most 100,000 ids).
DemoSelection ParseDemoSelection(const std::string& text);

}  // namespace bc::app
