#pragma once
// The thread that owns the arm and camera: a 10 Hz preview while idle, and
// the recording and trial loops as jobs. It writes through its own db::Store.
// The UI reads its state and the newest frame by copy (mutex-guarded slots),
// so the loops never wait on drawing; the e-stop reaches the arm from the UI
// thread at once (Arm::EmergencyStop is thread-safe by contract).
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
#include "engine/arm.hpp"
#include "engine/camera.hpp"

namespace bc::app::console {

/// A real arm and camera (null: the simulator builds a scene per job).
struct Hardware {
  std::unique_ptr<Arm> arm;
  std::unique_ptr<Camera> camera;
  std::string driver = "ssc32";  ///< stored with demos and trials
  std::string config;            ///< calibration used, stored with demos
  /// Reopens the arm's port after it dropped (USB unplugged, board reset);
  /// sends no move. Called by the worker only; may be empty.
  std::function<Status()> reconnect;
};

struct RigOptions {
  std::string db_path;
  std::unique_ptr<Hardware> hardware;  ///< null: simulated arm
  std::unique_ptr<Teleop> gamepad;     ///< optional, polled while recording
  std::uint64_t seed = 0;              ///< sim scenes: demo i uses DeriveSeed(seed, i)
};

/// What the UI shows of the rig, copied out under the lock.
struct RigStatus {
  RigJob job = RigJob::kIdle;
  int ticks = 0;
  int closures = 0;
  int trial_steps = 100;
  bool awaiting_score = false;
  bool estopped = false;
  Joints joints{};
  bool joints_ok = false;
  std::string fault;
  std::string notice;
  std::optional<DemoInfo> last_demo;
  std::optional<std::chrono::steady_clock::time_point> last_demo_end;
  std::optional<TrialInfo> last_trial;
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
  /// False when busy. `expert`: the sim's scripted expert records it.
  bool StartRecording(double offset, bool expert);
  /// Ends the demo in progress: kept (complete) or discarded; `rerecord`
  /// starts the next one at the same placement right after.
  void StopRecording(bool keep, bool rerecord);
  bool StartTrial(std::int64_t model_id, double offset, bool paced);
  void AbortTrial();
  /// The operator's answer to "settled on the plant?" (hardware trials).
  void Score(bool success);
  /// Drives the arm back to the start pose (sim: a fresh scene).
  bool Home();
  /// Stops the arm at once and ends the demo (cut short) or trial (aborted).
  void EmergencyStop();
  KeyboardTeleop& keyboard() { return keyboard_; }

  bool sim() const { return hardware_ == nullptr; }
  std::string ArmDescription() const;
  std::string CameraDescription() const;
  /// Ends the job in progress (a demo is kept, marked cut short) and joins.
  void Shutdown();

 private:
  struct Job {
    enum Kind { kRecord, kExpert, kTrial, kHome } kind = kRecord;
    double offset = -1.0;
    std::int64_t model_id = 0;
    bool paced = true;
  };
  struct SimScene;

  bool Submit(const Job& job);
  void Run();
  void PreviewTick();
  void RunJob(const Job& job);
  void Record(const Job& job);
  void Expert(const Job& job);
  void Trial(const Job& job);
  void HomeArm();
  void Publish(const Frame* frame, const Joints* joints);
  void SetArm(Arm* arm);
  std::uint64_t NextSeed();

  std::unique_ptr<Hardware> hardware_;
  db::Store store_;  // used by the worker thread only
  std::uint64_t seed_;
  std::uint64_t seed_index_ = 0;
  KeyboardTeleop keyboard_;

  mutable std::mutex mutex_;  // guards status_, frame_, job_, placement_, score_
  std::condition_variable wake_;
  RigStatus status_;
  Frame frame_;
  bool have_frame_ = false;
  std::optional<Job> job_;
  double placement_ = -1.0;
  bool placement_changed_ = true;
  std::optional<bool> score_;
  bool rerecord_ = false;

  std::mutex arm_mutex_;  // guards current_arm_ against the worker swapping scenes
  Arm* current_arm_ = nullptr;

  std::atomic<bool> stop_{false};   // ends a demo cut short
  std::atomic<bool> abort_{false};  // ends a trial aborted
  std::atomic<bool> quit_{false};
  std::unique_ptr<SimScene> preview_;                       // worker thread only
  std::chrono::steady_clock::time_point last_reconnect_{};  // worker thread only
  std::thread thread_;
};

}  // namespace bc::app::console
