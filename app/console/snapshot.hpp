#pragma once
// Everything the screens read, copied once per UI tick from the workers and
// the UI thread's store (so a screen never touches a lock, a thread or SQL),
// and the commands screens hand back for the console to carry out.
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "app/services/training.hpp"
#include "app/sweep/train_plan.hpp"
#include "drivers/sim/bench.hpp"
#include "engine/records.hpp"
#include "engine/types.hpp"
#include "reports/format.hpp"
#include "reports/table1.hpp"

namespace bc::app::console {

enum class RigJob { kIdle, kRecording, kTrial, kReplay };

/// What every key that would move the arm says under a latched stop.
inline constexpr const char* kEstopRefusal = "E-STOP latched: R releases";

namespace cmd {
struct SetPlacement {
  double offset;
};
struct SetBench {
  sim::Bench bench;  ///< the sim demos' bench from now on
};
struct StartRecording {
  double offset;
  bool expert;
};
struct StopRecording {
  bool keep;
  bool rerecord;
};
struct Teleop {
  int joint;
  double direction;
};  ///< nudge a joint; direction +-1
struct Halt {};
struct Home {};
struct StartTraining {
  std::vector<TrainRequest> plan;
};
struct CancelTraining {};
struct StartTrial {
  std::int64_t model_id;
  double offset;
  bool paced;
  int count = 1;                      ///< trials in the series
  std::optional<std::uint64_t> seed;  ///< a sim rerun's scene (its stored seed)
};
struct ContinueSeries {};  ///< the plant is placed: the series' next trial (hardware)
struct AbortTrial {};
struct Score {
  bool success;
};
struct Export {
  reports::Format format;
  std::string path;
  bool replace = false;  ///< the operator agreed to replace an existing file
};
struct EmergencyStop {};
struct ReleaseStop {};  ///< the operator confirmed: clear the latch (nothing moves)
struct Notice {
  std::string text;
};  ///< a line on the status line (a refused key says why)

/// The console's one open y/n question. There is at most one at a time, held
/// by the console (never by a screen), and drawn whole on the modal line in
/// place of the key rows, which no screen's layout can push off. Only y (or
/// Y) answers yes; the stop cancels it (and stops); any other key is a no and
/// is not acted on.
struct Question {
  enum class Kind {
    kNone,
    kReleaseStop,     ///< "release the E-STOP? y/n": y clears the latch (nothing moves)
    kQuit,            ///< quitting would lose or cut something short (Ctrl-C again quits too)
    kBringUp,         ///< Home's question before unpowered servos come up
    kReplaceExport,   ///< "replace <path>? y/n": y writes `replace_with`
    kCancelTraining,  ///< "cancel training ...? y/n": y cancels the run
    kKeepUnclosed,    ///< Enter on a demo that never closed while centred: y keeps it
    kExcludeDemo,     ///< "exclude demo 12 ...? y/n": y excludes `demo_id` for `reason`
    kIncludeDemo,     ///< "include demo 12 again? y/n"
    kReplayDemo,      ///< "replay demo 12 on the arm ...? y/n": y replays `demo_id`
  };
  Question() = default;
  Question(Kind k, std::string question, std::string if_declined,
           std::optional<Export> replace = std::nullopt)
      : kind(k),
        text(std::move(question)),
        declined(std::move(if_declined)),
        replace_with(std::move(replace)) {}
  Kind kind = Kind::kNone;
  std::string text;                    ///< the question as shown ("replace exports/x.csv? y/n")
  std::string declined;                ///< the notice after any answer but y
  std::optional<Export> replace_with;  ///< kReplaceExport: the export y runs
  std::int64_t demo_id = 0;            ///< kExcludeDemo, kIncludeDemo, kReplayDemo
  std::string reason;                  ///< kExcludeDemo: stored with the exclusion
  bool open() const { return kind != Kind::kNone; }
};

struct Ask {
  Question question;
};  ///< open `question` (the console holds it until it is answered or a stop cancels it)
}  // namespace cmd

using Question = cmd::Question;

using Command =
    std::variant<cmd::SetPlacement, cmd::SetBench, cmd::StartRecording, cmd::StopRecording,
                 cmd::Teleop, cmd::Halt, cmd::Home, cmd::StartTraining, cmd::CancelTraining,
                 cmd::StartTrial, cmd::ContinueSeries, cmd::AbortTrial, cmd::Score, cmd::Export,
                 cmd::EmergencyStop, cmd::ReleaseStop, cmd::Notice, cmd::Ask>;

struct PlacementCounts {
  std::string placement;  ///< PlacementLabel
  int complete = 0, discarded = 0, cut_short = 0, recording = 0;
  int excluded = 0;  ///< of any status, excluded by the operator (not in the other counts)
};

struct ModelSummary {
  std::int64_t id = 0;
  ActionRep rep = ActionRep::kDelta;
  int demos = 0;                  ///< training-set size
  double test_mse = 0.0;          ///< rad^2
  reports::SuccessCount success;  ///< k/n, and the aborted and e-stopped trials beside it
  std::optional<std::int64_t> superseded_by;  ///< a retrain in its cell: kept, not counted
};

struct TrainState {
  bool running = false;
  int job = 0, jobs = 0;  ///< 1-based model of the plan being trained
  std::string what;       ///< "delta N=4"
  nn::TrainProgress progress;
  std::deque<double> losses;  ///< recent batch losses, oldest first
  std::string message;        ///< last outcome ("model 7 stored", "cancelled", an error)
};

struct StationSnapshot {
  // station
  bool sim = true;
  std::string arm, camera, teleop, db_path, colour_mode;
  Joints joints{};
  bool joints_ok = false;
  std::optional<Frame> live;
  std::uint64_t live_version = 0;
  std::string last_fault;
  bool estopped = false;     ///< the stop is latched (rig worker)
  int stops = 0;             ///< stops latched this session (the first on hardware explains itself)
  bool held_ok = false;      ///< the stop held and the pose was read back
  bool stop_failed = false;  ///< the arm's EmergencyStop reported a fault
  Joints held{};             ///< radians, the pose held (when held_ok)
  std::string estop_fault;   ///< why the stop failed or the pose is unknown
  Question question;         ///< the one open y/n question, if any (the console's)
  std::string notice;        ///< last message for the operator
  std::string too_small;     ///< TooSmallMessage of the terminal: "" when the console fits

  // store
  std::vector<PlacementCounts> demos;
  int demo_total = 0;
  std::vector<PoolDemo> pool;  ///< complete demos, for the Train form's bounds
  std::vector<ModelSummary> models;
  std::vector<TrialInfo> recent_trials;  ///< newest last
  int trial_total = 0;

  // the rig worker
  RigJob job = RigJob::kIdle;
  int ticks = 0;                    ///< of the demo or trial in progress
  std::string recording_placement;  ///< PlacementLabel of the demo being recorded (not cut short)
  int closures = 0;                 ///< trial or demo in progress
  int centred_closures = -1;        ///< demo in progress, plant centred; -1: cannot tell
  int trial_steps = 100;
  bool awaiting_score = false;        ///< hardware trial ended: operator must score
  std::optional<DemoInfo> last_demo;  ///< as finished
  int last_demo_closures = 0, last_demo_centred = -1;  ///< as closures, centred_closures
  double since_last_demo_s = -1.0;                     ///< reset timer; < 0 before the first demo
  std::optional<TrialInfo> last_trial;
  // the trial series (N trials per Enter) in progress or last run
  int series_total = 0;                  ///< trials asked for; 0 before the first series
  int series_run = 0;                    ///< trials of it stored so far
  reports::SuccessCount series;          ///< their outcomes
  double series_offset = 0.0;            ///< its placement
  bool awaiting_placement = false;       ///< hardware: "place the plant, then press Enter"
  std::optional<Frame> trial_reference;  ///< first frame of a demo at series_offset
  std::uint64_t trial_reference_version = 0;

  // collect
  std::optional<Frame> reference;  ///< first frame of an earlier demo at the chosen placement
  std::uint64_t reference_version = 0;

  // train
  TrainState train;

  // reports
  std::vector<reports::Table1Row> table1;  ///< Table I as the export builds it
  std::string export_name;  ///< what export files are named after ("bcstation": the store's name)
  /// Export targets already on disk (of ReportsScreen::ExportPaths); replacing one is asked first.
  std::vector<std::string> existing_exports;
};

}  // namespace bc::app::console
