#pragma once
// Test doubles for the engine's loops: a kinematic arm that moves exactly to
// each command, a camera that paints the base angle into the frame, teleops
// from a script, and in-memory sinks.
#include <chrono>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "engine/arm.hpp"
#include "engine/camera.hpp"
#include "engine/sinks.hpp"
#include "engine/teleop.hpp"

namespace bc::testing {

class FakeArm : public Arm {
 public:
  Joints joints{};
  std::vector<Joints> written;
  int fail_read_at = -1;  ///< 0-based read index that fails
  int fail_write_at = -1;
  bool fail_estop = false;  ///< every EmergencyStop fails (the port is gone)
  int estops = 0;
  int reads = 0;

  Status Read(Joints& out) override {
    if (reads++ == fail_read_at) return Status::Fault("fake arm: read failed");
    out = joints;
    return {};
  }
  Status Write(const Joints& target) override {
    if (static_cast<int>(written.size()) == fail_write_at) {
      written.push_back(target);
      return Status::Fault("fake arm: write failed");
    }
    written.push_back(target);
    joints = target;
    return {};
  }
  Status EmergencyStop() override {
    ++estops;
    if (fail_estop) return Status::Fault(StatusCode::kDisconnected, "fake arm: stop failed");
    return {};
  }
  const JointLimits& Limits() const override { return kAl5dLimits; }
  std::string Describe() const override { return "fake"; }
};

/// Paints frame n with value n in its first byte and the base angle in the
/// second, so tests can tell which frame was stored.
class FakeCamera : public Camera {
 public:
  explicit FakeCamera(const FakeArm& arm) : arm_(arm) {}
  int grabs = 0;
  Status Grab(Frame& out) override {
    out.rgb.fill(200);
    out.rgb[0] = static_cast<std::uint8_t>(grabs++ & 0xff);
    out.rgb[1] = static_cast<std::uint8_t>(128 + 100 * arm_.joints[0]);
    return {};
  }
  std::string Describe() const override { return "fake camera"; }

 private:
  const FakeArm& arm_;
};

/// A camera whose grab at `stall_at` takes `stall` (a driver that hangs).
class StallingCamera final : public Camera {
 public:
  StallingCamera(Camera& inner, int stall_at, std::chrono::milliseconds stall)
      : inner_(inner), stall_at_(stall_at), stall_(stall) {}
  Status Grab(Frame& out) override {
    if (grabs_++ == stall_at_) std::this_thread::sleep_for(stall_);
    return inner_.Grab(out);
  }
  std::string Describe() const override { return "stalling"; }

 private:
  Camera& inner_;
  int stall_at_;
  std::chrono::milliseconds stall_;
  int grabs_ = 0;
};

class ScriptedTeleop : public Teleop {
 public:
  explicit ScriptedTeleop(std::function<TeleopCommand(int)> script) : script_(std::move(script)) {}
  Status Poll(TeleopCommand& out) override {
    out = script_(n_++);
    return {};
  }
  std::string Describe() const override { return "script"; }

 private:
  std::function<TeleopCommand(int)> script_;
  int n_ = 0;
};

class MemoryDemoSink : public DemoSink {
 public:
  std::vector<FrameRecord> frames;
  DemoInfo finished;
  int finishes = 0;
  int fail_append_at = -1;
  Status Append(const FrameRecord& f) override {
    if (static_cast<int>(frames.size()) == fail_append_at) return Status::Fault("disk full");
    frames.push_back(f);
    return {};
  }
  Status Finish(const DemoInfo& info) override {
    finished = info;
    ++finishes;
    return {};
  }
};

class MemoryTrialSink : public TrialSink {
 public:
  std::vector<TrialStep> steps;
  TrialInfo finished;
  int finishes = 0;
  Status AppendStep(const TrialStep& s) override {
    steps.push_back(s);
    return {};
  }
  Status Finish(const TrialInfo& info) override {
    finished = info;
    ++finishes;
    return {};
  }
};

}  // namespace bc::testing
