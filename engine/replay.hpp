#pragma once
// Demo replay (LeRobot's `replay`, robomimic's playback): a stored demo's
// joint trajectory sent back to an arm at the loop's rate, through the
// SafetyClamp with the stop live, while the camera records what it sees.
// Tick t: grab the frame, read the pose back a'[t], hand both to the sink,
// then command SafetyClamp(a[t+1], a'[t]), the pose the demo reached next.
// The comparison with the demo (ReplayCompare) is pure arithmetic over the
// stored and replayed ticks.
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/arm.hpp"
#include "engine/camera.hpp"
#include "engine/clock.hpp"
#include "engine/records.hpp"

namespace bc {

/// A replay of a stored demo (`demos replay`, engine/replay.hpp): its ticks
/// are stored with it (db replay_frames), its comparison with the demo as JSON.
struct ReplayInfo {
  std::int64_t id = 0;
  std::int64_t demo_id = 0;
  std::string driver;  ///< "sim", "rehearsal", "ssc32"
  std::string clock;   ///< "wall" or "virtual"
  std::int64_t started_ms = 0;
  std::int64_t ended_ms = 0;
  std::string status = "running";  ///< "running", "complete", "cut_short"
  int frame_count = 0;
  std::string fault;
  std::optional<int> late_ticks;
  std::optional<double> worst_period_ms;
  std::uint64_t seed = 0;  ///< the simulated scene (0 on the real arm)
  std::string config;      ///< the scene's config JSON, or the calibration hash
  std::string report;      ///< the comparison with the demo, JSON; empty while running
  std::int64_t writer_pid = 0;
};

/// One replayed tick.
struct ReplayTick {
  int index = 0;
  std::int64_t t_ms = 0;
  Joints read{};  ///< a'[t], read back
  Joints
      command{};  ///< what was sent after it (SafetyClamp(a[t+1], a'[t])); the last tick sends none
  Frame frame;
};

class ReplaySink {
 public:
  virtual ~ReplaySink() = default;
  virtual Status Append(const ReplayTick& tick) = 0;
};

struct ReplayRun {
  Status status;          ///< the fault (or stop) that ended it early, else ok
  int ticks = 0;          ///< stored
  bool complete = false;  ///< every frame of the demo replayed
  int late_ticks = 0;
  std::optional<double> worst_period_ms;
  std::string loop_scheduling;
};

/// Replays `joints` (a[0..T-1]): T ticks, the last one only grabbing and
/// reading. `stop` (may be null) is polled each tick: set, the arm is
/// stopped and the run ends "interrupted". Any fault of Grab, Read, Write or
/// the sink stops the arm (EmergencyStop, reported too when it fails) and
/// ends the run, keeping the ticks appended. `on_tick` may be empty.
ReplayRun ReplayJoints(Arm& arm, Camera& camera, Clock& clock, const std::vector<Joints>& joints,
                       ReplaySink& sink, const std::atomic<bool>* stop = nullptr,
                       const std::function<void(const ReplayTick&)>& on_tick = {},
                       bool realtime = true);

/// How closely a replay reproduced its demo, over the ticks both have.
struct ReplayComparison {
  int frames = 0;        ///< compared
  Joints joint_rms{};    ///< per joint, rad: read back vs the demo's
  double rms_rad = 0.0;  ///< over every joint and tick
  double max_rad = 0.0;  ///< the largest single error
  int max_joint = 0, max_frame = 0;
  double image_mean = 0.0;   ///< mean |replay - demo| over every byte, 0..255
  double image_worst = 0.0;  ///< the worst frame's mean
  int image_worst_frame = 0;
  double image_first = 0.0, image_last = 0.0;  ///< the first and last frames' means
};

/// Compares replayed ticks with the demo's frames, index by index.
ReplayComparison CompareReplay(const std::vector<FrameRecord>& demo,
                               const std::vector<ReplayTick>& replay);

/// Mean absolute difference of two frames' bytes, 0..255.
double FrameDifference(const Frame& a, const Frame& b);

}  // namespace bc
