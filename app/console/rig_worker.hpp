#pragma once
// The thread that owns the arm and camera: a 10 Hz preview while idle, and
// the recording and trial loops as jobs. It writes through its own db::Store.
// The UI reads its state and the newest frame by copy (mutex-guarded slots),
// so the loops never wait on drawing.
//
// Every arm the worker drives is an ArmComponent (engine/arm_component.hpp):
// active only while a job runs, inactive while idle. The emergency stop
// reaches the arm from the UI thread at once and latches (ISO 13850): the arm
// holds the pose it had, the keyboard's queued motion and any job not yet
// started are dropped, no command is sent after it, and no job that moves the
// arm starts until ReleaseStop(), which itself sends nothing to the arm.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "app/console/keyboard_teleop.hpp"
#include "app/console/snapshot.hpp"
#include "db/store.hpp"
#include "drivers/sim/bench.hpp"
#include "engine/arm.hpp"
#include "engine/arm_component.hpp"
#include "engine/camera.hpp"

namespace bc::app::console {

/// A real arm and camera (null: the simulator builds a scene per job). The
/// worker wraps the arm in an ArmComponent, which reconnects a dropped port
/// through the driver's OnRecover.
struct Hardware {
  /// Kept alive as long as the arm and camera (destroyed after them): what
  /// stands behind a rehearsal's port and camera.
  std::shared_ptr<void> owner;
  std::unique_ptr<Arm> arm;
  std::unique_ptr<Camera> camera;
  std::string driver = "ssc32";  ///< stored with demos and trials
  std::string config;            ///< calibration used, stored with demos
  /// True while some servo has no pulse yet (after power-up): Home brings the
  /// arm up from its park pose, once the operator confirmed. Null: never.
  std::function<bool()> needs_bring_up;
  /// Drives the servos to the park pose one at a time (Ssc32Arm::BringUp);
  /// `cancelled` is the latched stop.
  std::function<bc::Status(const std::function<bool()>& cancelled)> bring_up;
  std::string park_text;  ///< the park pose, for the operator ("base 1500 us, ...")
  /// A rehearsal: the plant placed in its simulated world for a placement
  /// (the idle preview, each demo and trial), the servos left as they are;
  /// returns the scene's config JSON, stored with the demo. Null: the operator
  /// places a real plant.
  std::function<std::string(double offset, std::uint64_t seed, const sim::Bench& bench)>
      place_scene;
};

struct RigOptions {
  std::string db_path;
  std::unique_ptr<Hardware> hardware;  ///< null: simulated arm
  /// Optional: polled while recording, and for its e-stop button in every
  /// other state (idle, trials, homing); that button latches like Space.
  std::unique_ptr<Teleop> gamepad;
  std::uint64_t seed = 0;  ///< sim scenes: demo i uses DeriveSeed(seed, i)
};

/// What the UI shows of the rig, copied out under the lock.
struct RigStatus {
  RigJob job = RigJob::kIdle;
  int ticks = 0;
  int closures = 0;  ///< of the trial or demo in progress
  /// Of the demo in progress: closures made with the plant centred (sim
  /// ground truth); -1 where nothing can tell (the real arm).
  int centred_closures = -1;
  int trial_steps = 100;
  bool awaiting_score = false;
  bool estopped = false;     ///< latched: nothing moves until ReleaseStop
  int stops = 0;             ///< emergency stops latched this session
  bool held_ok = false;      ///< the stop held and the pose was read back
  bool stop_failed = false;  ///< the arm's EmergencyStop reported a fault
  Joints held{};             ///< radians, the pose the stop holds (when held_ok)
  std::string estop_fault;   ///< why the stop failed or the pose is unknown
  Joints joints{};
  bool joints_ok = false;
  std::string fault;
  bool fault_is_stop = false;  ///< `fault` only says the emergency stop ended the job
  std::string notice;
  std::optional<DemoInfo> last_demo;
  /// The last demo's closures and centred closures (as closures and
  /// centred_closures were when it ended).
  int last_demo_closures = 0, last_demo_centred = -1;
  std::optional<std::chrono::steady_clock::time_point> last_demo_end;
  std::optional<TrialInfo> last_trial;
  /// The trial series (N trials per Enter) in progress or last run.
  int series_total = 0;             ///< trials asked for (0: none run yet)
  int series_run = 0;               ///< trials run so far (stored)
  reports::SuccessCount series;     ///< their outcomes
  double series_offset = 0.0;       ///< the placement of the series
  bool awaiting_placement = false;  ///< hardware: "place the plant, then Enter" between trials
  std::uint64_t frame_version = 0;
  std::uint64_t store_version = 0;  ///< bumped whenever a demo or trial is stored
};

/// Public members are thread-safe (called from the UI thread); the loops run
/// on the worker's own thread. Not copyable.
class RigWorker {
 public:
  /// Opens the worker's Store (throws StoreError) and starts the thread.
  explicit RigWorker(RigOptions options);
  ~RigWorker();
  RigWorker(const RigWorker&) = delete;
  RigWorker& operator=(const RigWorker&) = delete;

  RigStatus Status() const;
  /// The newest frame; false before the first.
  bool CopyFrame(Frame& out, std::uint64_t& version) const;

  /// The scene the idle preview shows (sim) and the next demo's placement.
  void SetPlacement(double offset);
  /// The bench the preview shows and sim demos are recorded on (and store);
  /// bench:1 until set. Trials run on the bench of their model's demos.
  void SetBench(const sim::Bench& bench);
  /// Refused (kEstop) under a latched stop, (kBusy) while busy, (kInactive)
  /// for the expert on hardware. `expert`: the sim's scripted expert records it.
  bc::Status StartRecording(double offset, bool expert);
  /// Ends the demo in progress: kept (complete) or discarded; `rerecord`
  /// starts the next one at the same placement right after.
  void StopRecording(bool keep, bool rerecord);
  /// `count` trials (a series) at `offset`, the scene reset between them: in
  /// the sim each a fresh scene with its own seed (or `seed` for a single
  /// rerun of a stored scene); on hardware each after ContinueSeries, as the
  /// operator has placed the plant. The series ends early on an abort or a stop.
  bc::Status StartTrial(std::int64_t model_id, double offset, bool paced, int count = 1,
                        std::optional<std::uint64_t> seed = std::nullopt);
  /// Replays stored demo `demo_id` (app/services/replay.hpp): the arm driven
  /// to its start pose, then its joints at 10 Hz through the SafetyClamp,
  /// stored as a replay of the demo; the stop ends it. In the sim, in the
  /// demo's own scene; in a rehearsal, with the plant placed as the demo's.
  /// Refused (kEstop) under a latched stop, (kBusy) while busy, (kInactive)
  /// on hardware whose servos are not up yet (Home first).
  bc::Status StartReplay(std::int64_t demo_id);
  /// Aborts the trial in progress and ends its series.
  void AbortTrial();
  /// The operator placed the plant: the series' next trial starts (hardware).
  void ContinueSeries();
  /// The operator's answer to "settled on the plant?" (hardware trials).
  void Score(bool success);
  /// Drives the arm back to the start pose (sim: a fresh scene). On hardware
  /// with servos not yet driven it is refused (kInactive) until the operator
  /// answered BringUpQuestion() with ConfirmBringUp(); a second Home is no
  /// answer, so a held or repeated key never brings the servos up. The job
  /// ends with a notice of the pose it reached (read back).
  bc::Status Home();
  /// True on hardware whose servos have no pulse yet: Home must be confirmed.
  bool NeedsBringUp() const;
  /// "servos off: put the arm by hand near its park pose (...) ...? y/n".
  std::string BringUpQuestion() const;
  /// The operator answered y: the servos come up one at a time (base and
  /// wrist first, shoulder last), then the arm homes.
  bc::Status ConfirmBringUp();
  /// Latches the stop: holds the arm where it is, drops queued teleop motion
  /// and jobs not yet started, ends the demo (cut short) or trial (aborted).
  /// Training is not the rig's and goes on.
  void EmergencyStop();
  /// Clears the latch. Sends nothing to the arm (it stays where it is, inactive
  /// until the next job). Refused (kBusy) while the stopped job is still ending.
  bc::Status ReleaseStop();
  KeyboardTeleop& keyboard() { return keyboard_; }

  bool sim() const { return hardware_ == nullptr; }
  /// The driver stored with this rig's demos and trials ("sim", "ssc32").
  std::string driver() const { return hardware_ ? hardware_->driver : "sim"; }
  std::string ArmDescription() const;
  std::string CameraDescription() const;
  /// Ends the job in progress (a demo is kept, marked cut short) and joins.
  void Shutdown();

 private:
  /// Records a job's fault (mutex_ held); one that only reports the latched
  /// emergency stop is cleared when the stop is released.
  void SetFaultLocked(const bc::Status& s);
  struct Job {
    enum Kind { kRecord, kExpert, kTrial, kHome, kReplay } kind = kRecord;
    double offset = -1.0;
    std::int64_t model_id = 0;  ///< a trial's model; a replay's demo
    bool paced = true;
    int count = 1;                      ///< trials in the series
    std::optional<std::uint64_t> seed;  ///< a sim rerun's scene
    std::optional<sim::Bench> bench;    ///< a sim demo's bench (set by StartRecording)
  };
  struct SimScene;

  bc::Status Submit(const Job& job);
  /// Activates `arm` and makes it the one the stop reaches, unless the stop is
  /// latched or activation fails: then nothing changes and the job must not run.
  bc::Status Engage(ArmComponent& arm);
  /// A sim job's scene after the job becomes the preview, so the pose shown
  /// is the pose the job left (under a stop: the pose held).
  void EndSimJob(std::unique_ptr<SimScene> scene);
  /// The idle preview's simulated scene at `offset` on `bench` (wall clock).
  std::unique_ptr<SimScene> PreviewScene(double offset, const sim::Bench& bench) const;
  void Run();
  void PreviewTick();
  void RunJob(const Job& job);
  void Record(const Job& job);
  void Expert(const Job& job);
  void Series(const Job& job);
  /// One trial of a series; its outcome (nullopt when it never started).
  /// `faulted`: it was stored but ended on a fault, which ends the series.
  std::optional<TrialOutcome> Trial(const Job& job, bool& faulted);
  /// Hardware, between trials: waits for ContinueSeries; false when the
  /// series ends instead (abort, stop, quit).
  bool AwaitPlacement();
  void HomeArm();
  void Replay(const Job& job);
  void Publish(const Frame* frame, const Joints* joints);
  void SetArm(ArmComponent* arm);
  std::uint64_t NextSeed();

  std::unique_ptr<Hardware> hardware_;
  std::unique_ptr<ArmComponent> hw_arm_;  // owns hardware_->arm's driver
  db::Store store_;                       // used by the worker thread only
  std::uint64_t seed_;
  std::uint64_t seed_index_ = 0;
  KeyboardTeleop keyboard_;

  mutable std::mutex mutex_;  // guards status_, frame_, job_, placement_, bench_, score_
  std::condition_variable wake_;
  RigStatus status_;
  Frame frame_;
  bool have_frame_ = false;
  std::optional<Job> job_;
  double placement_ = -1.0;
  sim::Bench bench_ = sim::Bench::FromSeed(sim::kDefaultBenchSeed);
  bool placement_changed_ = true;
  std::optional<bool> score_;
  bool continue_ = false;            // ContinueSeries was asked
  bool bring_up_confirmed_ = false;  // the operator answered y to BringUpQuestion()
  bool rerecord_ = false;

  std::mutex arm_mutex_;  // guards current_arm_ and latched_'s changes against scene swaps
  ArmComponent* current_arm_ = nullptr;
  std::atomic<bool> latched_{false};  // set under arm_mutex_

  std::atomic<bool> stop_{false};   // ends a demo cut short
  std::atomic<bool> abort_{false};  // ends a trial aborted
  std::atomic<bool> estop_{false};  // set with abort_ by the e-stop: the trial ends e-stopped
  std::atomic<bool> quit_{false};
  std::unique_ptr<SimScene> preview_;                       // worker thread only
  std::chrono::steady_clock::time_point last_reconnect_{};  // worker thread only
  std::thread thread_;
};

}  // namespace bc::app::console
