#pragma once
// `--arm rehearsal`: the real SSC-32U driver (drivers/ssc32) talking over a
// pseudo-terminal, at the board's baud rate and reply timing, to a simulated
// board (sim_board.hpp) whose servos are the simulator's arm; the wrist
// camera renders that world; time is the wall clock. Only the driver's side
// is real code of the hardware path: demos, trials and Table I mean what they
// mean in the simulator.
//
// The arm persists across episodes, as a real one does: a new scene (the
// operator placing the plant) leaves the servos where they are, so each
// episode starts by homing the arm through the driver.
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "drivers/rehearsal/sim_board.hpp"
#include "drivers/sim/sim_operator.hpp"
#include "drivers/sim/sim_world.hpp"
#include "drivers/ssc32/ssc32_arm.hpp"
#include "engine/camera.hpp"
#include "engine/clock.hpp"
#include "engine/judge.hpp"
#include "engine/teleop.hpp"

namespace bc::rehearsal {

/// The simulated servos' true mapping: the nominal AL5D calibration
/// (Calibration::Default) with a park pose at the simulator's start pose.
ssc32::Calibration RehearsalServos();

struct RehearsalOptions {
  sim::SimOptions sim;  ///< bench, camera latency, servo model (start_pose is ignored)
  BoardOptions board;   ///< baud, wire faults, the servos' true mapping
  /// The driver's calibration (a file from `calibrate`); empty: the servos'
  /// own, i.e. a perfect calibration.
  std::optional<ssc32::Calibration> calibration;
  /// The driver's reply deadline beyond the bytes' wire time.
  std::chrono::milliseconds reply_timeout{100};
  /// The driver's wait after each servo's first move in BringUp.
  std::chrono::milliseconds bring_up_pause{1000};
  /// Connect the rig's own driver. Off: the port is left for a command that
  /// opens it itself (`hw check`, `calibrate`), exactly as on the real arm.
  bool connect = true;
};

/// A steady clock that can be read from any thread (the board's and the
/// loop's): milliseconds since construction. WaitNextTick sleeps one tick.
class SteadyClock final : public Clock {
 public:
  SteadyClock() : start_(std::chrono::steady_clock::now()) {}
  std::int64_t NowMs() const override;
  bool WaitNextTick() override;
  void Restart() override {}
  bool IsVirtual() const override { return false; }

 private:
  std::chrono::steady_clock::time_point start_;
};

/// Not copyable. The driver is for one thread (the loop's), as on the real
/// arm; EmergencyStop from any.
class RehearsalRig {
 public:
  /// Builds the world with the arm resting at the driver's park pose (where
  /// the operator leaves it by hand; the servos' park without one), starts
  /// the board powered up with every channel off, and connects the driver.
  /// Throws ssc32::Ssc32Error or std::runtime_error.
  explicit RehearsalRig(RehearsalOptions options);
  ~RehearsalRig();
  RehearsalRig(const RehearsalRig&) = delete;
  RehearsalRig& operator=(const RehearsalRig&) = delete;

  /// The real driver. Null after ReleaseDriver, or when not connected.
  ssc32::Ssc32Arm* driver() { return driver_.get(); }
  /// Hands the driver to an owner that outlives no rig (the console's).
  std::unique_ptr<ssc32::Ssc32Arm> ReleaseDriver() { return std::move(driver_); }
  SimBoard& board() { return *board_; }
  const RehearsalOptions& options() const { return options_; }

  /// A new scene at `offset` with `seed` on `bench`: the plant placed anew,
  /// the servos left as they are.
  void PlaceScene(double offset, std::uint64_t seed, const sim::Bench& bench);
  /// What the operator does before a bring-up: put the limp arm by hand at
  /// the park pose (in the same scene). Only while no servo has a pulse (after
  /// power-up or a brown-out); false, and nothing moved, otherwise.
  bool RestLimpArmAtPark();
  /// The wrist camera on the world (locks it for each grab).
  Camera& camera() { return camera_; }
  /// The world's ground truth now, for the trial judge.
  GroundTruth Truth() const;
  /// What the camera would see of the plant with the horns at `q`.
  GroundTruth TruthAt(const Joints& q) const;
  /// The simulated operator `op` for this scene, driving through the wire
  /// (each poll under the world's lock). Valid until the next PlaceScene.
  std::unique_ptr<Teleop> Operator(sim::SimOperator op, std::uint64_t seed);
  /// The scene's config JSON (the simulator's), with "driver": "rehearsal"
  /// and the wire: baud, faults, the driver's calibration hash.
  std::string ConfigJson() const;
  double offset() const;
  /// The horns' angles now (radians): where the simulated arm is.
  Joints Horns() const;
  /// "rehearsal: ssc32 <port> ... over a simulated SSC-32U at 9600 baud".
  std::string Describe() const;

 private:
  class LockedCamera final : public Camera {
   public:
    explicit LockedCamera(RehearsalRig& rig) : rig_(rig) {}
    Status Grab(Frame& out) override;
    std::string Describe() const override { return "rehearsal wrist camera (sim 64x64)"; }

   private:
    RehearsalRig& rig_;
  };

  /// A new world (the caller holds world_mutex_) with the servos' pulses and horns given.
  void RebuildLocked(double offset, std::uint64_t seed, const sim::Bench& bench,
                     const Joints& pulses, const Joints& horns);

  RehearsalOptions options_;
  Joints park_{};  ///< where the limp arm rests before a bring-up (radians)
  SteadyClock clock_;
  mutable std::mutex world_mutex_;  // guards world_ and its arm (the board drives it)
  std::unique_ptr<sim::SimWorld> world_;
  std::unique_ptr<SimBoard> board_;
  std::unique_ptr<ssc32::Ssc32Arm> driver_;
  LockedCamera camera_{*this};
};

}  // namespace bc::rehearsal
