#pragma once
// The trial success rule (paper, Sec. III; DESIGN.md), in one place. A trial
// succeeds only with exactly one gripper closure, made while the arm has
// settled on the plant. Everything that scores a trial or checks a demo calls
// these functions.
#include <optional>
#include <vector>

#include "engine/records.hpp"

namespace bc {

/// Counts closures in a gripper series with hysteresis: a closure is the
/// gripper rising through kGripperCloseAbove from the open side; it re-arms
/// only after falling below kGripperOpenBelow. Radians in.
class ClosureDetector {
 public:
  explicit ClosureDetector(double initial_gripper = kGripperOpen);
  /// Feeds one step's gripper position; true when this step is a closure.
  bool Update(double gripper);
  bool closed() const { return closed_; }

 private:
  bool closed_;
};

/// Closure events of a step log (a step's closure is judged on its `joints`).
std::vector<ClosureEvent> FindClosures(const std::vector<TrialStep>& steps);

/// Image centre in pixel coordinates (x right, y down, pixel centres at +0.5).
inline constexpr double kImageCentrePx = kFrameSide / 2.0;

/// True when the plant is centred and visible enough (sim ground truth).
bool IsCentred(const GroundTruth& truth, const SuccessRule& rule = {});

/// The largest single-tick move of base..wrist_rotate over the
/// rule.settle_ticks ticks ending at step position `at`, and its joint, on
/// the angles rule.settle_on names: the horns when every step of the window
/// has them (simulator, schema 8 on), else the commanded angles; `on` says
/// which. Empty when the window is not complete (at < settle_ticks).
struct SettleMeasure {
  double step_rad = 0.0;
  int joint = 0;  ///< the first joint with the largest move (0 when none moved)
  SettleOn on = SettleOn::kCommands;
};
std::optional<SettleMeasure> MeasureSettle(const std::vector<TrialStep>& steps, int at,
                                           const SuccessRule& rule = {});

/// True when base..wrist_rotate moved at most rule.settle_step_rad per tick
/// over the rule.settle_ticks ticks ending at step `at` (MeasureSettle).
bool IsSettled(const std::vector<TrialStep>& steps, int at, const SuccessRule& rule = {});

/// How the trial's loop ended: it ran its steps, a fault stopped it (driver
/// error, non-finite command, store), the operator aborted it, or the
/// emergency stop did.
enum class TrialEnd { kRan, kFault, kAborted, kEstopped };

struct TrialScore {
  TrialOutcome outcome = TrialOutcome::kFailure;
  FailureReason reason = FailureReason::kNone;
  std::vector<ClosureEvent> closures;
  /// What the rule measured at the first closure; absent without a closure
  /// or when a fault, abort or stop decided the outcome first.
  std::optional<ClosureJudgement> judgement;
};

/// Automatic scoring from a complete step log with ground truth (sim). A
/// fault is a failure (reason kFault); an abort or e-stop is its own outcome,
/// not counted in k/n (IsScored); both take precedence over the closures.
/// One closure succeeds when centred and settled; else it fails as
/// kNotCentred (checked first) or kNotSettled.
TrialScore ScoreTrial(const std::vector<TrialStep>& steps, TrialEnd end = TrialEnd::kRan,
                      const SuccessRule& rule = {});

/// Scoring when the operator judged "settled on the plant" (hardware): the
/// closure count is still automatic.
TrialScore ScoreTrialByOperator(const std::vector<TrialStep>& steps, bool operator_says_settled,
                                TrialEnd end = TrialEnd::kRan);

}  // namespace bc
