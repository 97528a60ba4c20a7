#pragma once
// What the store keeps (DESIGN.md "Records"), as plain engine values. db/
// maps these to tables; reports/ and app/ read them. Times are Unix epoch
// milliseconds unless named t_ms (milliseconds since the episode started).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/teleop.hpp"
#include "engine/types.hpp"

namespace bc {

enum class DemoStatus {
  kRecording,  ///< being written; left so by a crash = interrupted (cut short)
  kComplete,
  kDiscarded,
  kCutShort,  ///< ended early by a driver fault; frames kept, `fault` says why
};
std::string_view ToString(DemoStatus s);
std::optional<DemoStatus> ParseDemoStatus(std::string_view s);

/// Lateral placement of the plant: -1 = the demonstrated left position, +1 =
/// the demonstrated right one, anything between is an intermediate offset.
/// Label "left", "right", or the offset printed with sign ("+0.50").
std::string PlacementLabel(double offset);
/// Parses "left", "right" or a number in [-1, 1]; nullopt otherwise.
std::optional<double> ParsePlacement(std::string_view s);

struct DemoInfo {
  std::int64_t id = 0;
  std::string placement;  ///< PlacementLabel(offset)
  double offset = 0.0;    ///< see PlacementLabel
  Joints start_pose{};    ///< radians
  std::string operator_name;
  std::string driver;  ///< "sim", "ssc32", "mock"
  std::int64_t started_ms = 0;
  std::int64_t ended_ms = 0;  ///< 0 while recording
  DemoStatus status = DemoStatus::kRecording;
  int frame_count = 0;
  double achieved_hz = 0.0;
  int late_ticks = 0;
  std::uint64_t seed = 0;  ///< sim scene/expert seed (0 on hardware)
  std::string config;      ///< sim config JSON or calibration hash
  std::string bench;       ///< simulated bench id ("bench:1", "randomised"); empty on hardware
  std::string fault;       ///< why it was cut short
  std::string notes;
  std::int64_t writer_pid = 0;  ///< process that records it (liveness of `recording`)
  /// Stored by `dataset import` (demos.origin 'imported'), not recorded by
  /// this station; set by the importer, never from a file's attributes.
  bool imported = false;
  /// Who drove the arm: DemoSource's text ("sim operator", "keyboard",
  /// "gamepad", "file"); empty when not known (stored before schema 7).
  std::string source;
  /// "wall" (real time, 10 Hz asked) or "virtual" (the simulator's clock);
  /// empty when not known.
  std::string clock;
  /// The longest tick on the wall clock, ms; empty on the virtual clock and
  /// when not measured.
  std::optional<double> worst_period_ms;
  /// Set while the demo is excluded from training, experiments and exports
  /// (demo_exclusions' newest row); the demo itself is never deleted.
  struct Exclusion {
    std::string reason;
    std::int64_t at_ms = 0;
  };
  std::optional<Exclusion> excluded;
};

/// The values of DemoInfo::source.
inline constexpr const char* kSourceSimOperator = "sim operator";
inline constexpr const char* kSourceSimScripted = "sim scripted expert";
inline constexpr const char* kSourceKeyboard = "keyboard";
inline constexpr const char* kSourceGamepad = "gamepad";
inline constexpr const char* kSourceFile = "file";

/// One 100 ms tick of a demo: the frame seen, the joints read (a[t]) and the
/// operator's command that produced a[t+1].
struct FrameRecord {
  int index = 0;
  std::int64_t t_ms = 0;
  Frame frame;
  /// a[t] read back, radians: on the SSC-32U its QP, the board's ramped
  /// commanded pulse (in the simulator the simulated board's), never the
  /// servo's measured angle; a stalled servo reads as arrived.
  Joints joints{};
  TeleopCommand command;
};

enum class ActionRep { kDelta, kPosition };
std::string_view ToString(ActionRep r);
std::optional<ActionRep> ParseActionRep(std::string_view s);

/// Hyper-parameters of the "cnn4-lstm" policy and its training.
struct HyperParams {
  int history = 20;  ///< H frames per window
  int conv1 = 16, conv2 = 32, conv3 = 64, conv4 = 64;
  int feature = 128;
  int hidden = 128;
  double lr = 1e-3;
  int batch = 32;  ///< windows per Adam step
  /// With patience: the most epochs (engine/nn/trainer.hpp says when it
  /// stops). Without (0, models stored before): the epochs run.
  int epochs = 100;
  /// Epochs without a 0.5% improvement of the best validation MSE before
  /// training stops; 0: run every epoch.
  int patience = 10;
  std::uint64_t seed = 0;
  bool operator==(const HyperParams&) const = default;
};

/// Per-joint standardisation of targets (training-set statistics).
struct Normalisation {
  Joints mean{};
  Joints std{};
  bool operator==(const Normalisation&) const = default;
};

/// Mean squared error in joint-position space, radians^2.
struct MseReport {
  double overall = 0.0;
  Joints per_joint{};
  bool operator==(const MseReport&) const = default;
};

struct EpochPoint {
  int epoch = 0;
  double train_loss = 0.0;  ///< standardised-target MSE, the optimised loss
  double val_mse = 0.0;     ///< joint-position MSE, radians^2
  double seconds = 0.0;     ///< wall time since training started
  bool operator==(const EpochPoint&) const = default;
};

struct ModelRecord {
  std::int64_t id = 0;
  std::string arch = "cnn4-lstm";
  ActionRep rep = ActionRep::kDelta;
  HyperParams hyper;
  std::vector<std::int64_t> train_demo_ids, val_demo_ids, test_demo_ids;
  std::uint64_t split_seed = 0;
  Normalisation norm;
  std::vector<float> weights;  ///< flat parameter vector (engine's layout)
  std::vector<EpochPoint> curve;
  int best_epoch = 0;
  MseReport train_mse, val_mse, test_mse;
  double wall_seconds = 0.0;
  std::string code_version;
  std::int64_t created_ms = 0;
  std::optional<std::int64_t> experiment_id;
  std::string notes;
  /// The model retrained into this model's cell after it: this one is kept
  /// with its trials but never counted.
  std::optional<std::int64_t> superseded_by;
};

/// True when the model's best epoch was the last it ran: it stopped at its
/// budget while the validation MSE was still falling (engine/nn/trainer.hpp).
bool StillImproving(const ModelRecord& m);

/// A trial's outcome. Success and failure are evidence about the model and
/// are counted in k/n; a trial the operator aborted or stopped with the
/// emergency stop is not, and is reported beside the count instead.
enum class TrialOutcome { kRunning, kSuccess, kFailure, kAborted, kEstopped };
/// Why a trial did not succeed: the failure's cause, or what stopped an
/// aborted (kAborted) or e-stopped (kEstop) trial. One closure that the rule
/// rejected is kNotCentred (the plant was off centre or not visible enough
/// at the closure, whether or not the arm was still) or kNotSettled (centred,
/// but the arm moved in the ticks before it; on hardware: the operator said
/// it had not settled on the plant). kEarlyClosure is what stores before
/// schema 8 called both; their migration splits it wherever the trial's
/// steps allow (db/rejudge.hpp).
enum class FailureReason {
  kNone,
  kNoClosure,
  kEarlyClosure,
  kRepeatedClosure,
  kFault,
  kAborted,
  kEstop,
  kNotCentred,
  kNotSettled
};
/// True for the outcomes counted in k/n (success, failure).
constexpr bool IsScored(TrialOutcome o) {
  return o == TrialOutcome::kSuccess || o == TrialOutcome::kFailure;
}
std::string_view ToString(TrialOutcome o);
std::string_view ToString(FailureReason r);
std::optional<TrialOutcome> ParseTrialOutcome(std::string_view s);
std::optional<FailureReason> ParseFailureReason(std::string_view s);

/// Simulator ground truth at one step (absent on hardware).
struct GroundTruth {
  double centre_x = 0.0, centre_y = 0.0;  ///< plant's projected centre, pixels (64x64 image)
  double visible = 0.0;                   ///< visible fraction of the plant, 0..1
  /// The physical arm's joint angles when the truth was taken (the servo
  /// horns after the servo model, radians): what an observer sees move,
  /// where the step's `joints` are the board's pulses. Absent in steps
  /// stored before schema 8.
  std::optional<Joints> horns;
  bool operator==(const GroundTruth&) const = default;
};

struct TrialStep {
  int index = 0;
  std::int64_t t_ms = 0;
  Joints joints{};   ///< a[t] read back, radians: commanded, not measured (FrameRecord::joints)
  Joints command{};  ///< a[t+1] sent after the safety clamp, radians
  std::optional<GroundTruth> truth;
  std::optional<Frame> frame;  ///< kept when the trial stores frames
};

struct ClosureEvent {
  int step = 0;
  std::int64_t t_ms = 0;
  bool operator==(const ClosureEvent&) const = default;
};

/// How a trial moved (engine/behaviour.hpp measures it from the steps).
struct BehaviourMetrics {
  /// Seconds from the first step to the first step at which the plant is
  /// centred (SuccessRule tolerances, sim ground truth); empty when it never
  /// is or the trial has no ground truth (hardware).
  std::optional<double> time_to_centre_s;
  double base_path_rad = 0.0;      ///< sum of |base[t+1] - base[t]| over the measured joints
  double max_base_step_rad = 0.0;  ///< the largest single-tick base move
  int base_overshoots = 0;      ///< sign changes of the base velocity (moves above the still band)
  double final_base_rad = 0.0;  ///< base angle at the last step
  bool operator==(const BehaviourMetrics&) const = default;
};

/// Which joint angles the success rule's "settled" looked at.
enum class SettleOn {
  kHorns,     ///< the physical arm (GroundTruth::horns, simulator): what an observer sees
  kCommands,  ///< the commanded angles read back (TrialStep::joints): stores before schema 8
};
std::string_view ToString(SettleOn s);
std::optional<SettleOn> ParseSettleOn(std::string_view s);

/// The success rule's tolerances (paper, Sec. III; engine/trial_rules.hpp
/// applies them). Stored with every automatically scored trial.
struct SuccessRule {
  double centre_tolerance_px = 5.0;  ///< |projected centre - image centre| per axis, 64x64 image
  double min_visible = 0.90;         ///< visible fraction of the plant at the closure
  int settle_ticks = 5;              ///< ticks before the closure that must be still
  double settle_step_rad = 0.02;     ///< max |q[t+1]-q[t]| of base..wrist_rotate in those ticks
  SettleOn settle_on = SettleOn::kHorns;
  bool operator==(const SuccessRule&) const = default;
};

/// What the rule measured at a trial's first closure.
struct ClosureJudgement {
  /// Projected plant centre minus image centre, pixels (x right, y down),
  /// and the visible fraction, at the closure: sim ground truth, absent on
  /// hardware.
  std::optional<double> dx_px, dy_px, visible;
  /// The largest single-tick move of base..wrist_rotate over the settle
  /// window ending at the closure, radians, and its joint (0 = base);
  /// absent when the closure came before the window was complete.
  std::optional<double> settle_step_rad;
  std::optional<int> settle_joint;
  /// The angles the settle step was measured on (the rule's choice when the
  /// window was not complete).
  SettleOn settled_on = SettleOn::kCommands;
  bool operator==(const ClosureJudgement&) const = default;
};

struct TrialInfo {
  std::int64_t id = 0;
  std::int64_t model_id = 0;
  std::optional<std::int64_t> experiment_id;
  std::string placement;
  double offset = 0.0;
  std::string driver;
  std::int64_t started_ms = 0;
  std::int64_t ended_ms = 0;  ///< 0 while running (or cut short by a crash)
  int step_count = 0;
  std::vector<ClosureEvent> closures;
  TrialOutcome outcome = TrialOutcome::kRunning;
  FailureReason reason = FailureReason::kNone;
  std::string scorer;  ///< "auto" (sim ground truth) or "operator"
  std::uint64_t seed = 0;
  std::string fault;
  std::string notes;
  std::int64_t writer_pid = 0;
  std::string bench;  ///< simulated bench id; empty on hardware
  /// Measured at the end of the trial; empty while running, for a trial
  /// without steps, and for trials stored before schema 3.
  std::optional<BehaviourMetrics> behaviour;
  /// The loop's timing, as DemoInfo's: "wall" or "virtual" (empty: not
  /// known), ticks that ran late and the longest wall-clock tick (ms).
  std::string clock;
  std::optional<int> late_ticks;
  std::optional<double> worst_period_ms;
  /// The rule an automatically scored trial was judged by (absent for the
  /// operator's judgement and while running), and what it measured at the
  /// first closure (absent without one).
  std::optional<SuccessRule> rule;
  std::optional<ClosureJudgement> judgement;
};

/// What ended a trial that was not judged on its closures, for `db check`
/// and the console: "by the operator after 37 steps (3.7 s)", "emergency
/// stop after 12 steps (1.2 s)", or the stored fault text. Empty for a
/// trial judged on its closures.
std::string StopDescription(const TrialInfo& t);

/// A loop's timing for `db check`, `trials list` and the console: "3 late
/// ticks, worst tick 180 ms", "no late tick, worst tick 104 ms", or without
/// the worst tick when it was not measured ("1 late tick").
std::string LoopTiming(int late_ticks, const std::optional<double>& worst_period_ms);

struct ExperimentRecord {
  std::int64_t id = 0;
  std::string name;
  std::string config_json;  ///< counts, reps, seeds, trials, placements
  std::string status;       ///< "running" | "complete" | "stopped" (by a fault: notes say which)
  std::int64_t created_ms = 0;
  std::int64_t finished_ms = 0;
  std::string notes;
};

}  // namespace bc
