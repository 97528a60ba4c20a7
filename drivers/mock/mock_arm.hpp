#pragma once
// A scriptable Arm for headless tests of the loops: it records every command,
// answers reads from a script (a queue, a function of the last command, or
// an echo of it), and injects faults on request (fail the Nth read or write,
// hang for a while, return garbage). Counting is 1-based: FailReadAt(3) fails
// the third Read. Not thread-safe, except EmergencyStop().
#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "engine/arm.hpp"

namespace bc::mock {

enum class Garbage { kNaN, kOutOfRange };

class MockArm final : public bc::Arm {
 public:
  /// Reads echo the last command (initially `initial`) until scripted otherwise.
  explicit MockArm(const Joints& initial = {}, const JointLimits& limits = kAl5dLimits);

  Status Read(Joints& out) override;
  Status Write(const Joints& target) override;
  Status EmergencyStop() override;
  const JointLimits& Limits() const override { return limits_; }
  std::string Describe() const override { return "mock arm"; }

  // Scripted joints. A queued value wins over the response function; an empty
  // queue and no function echo the last command.
  void QueueReads(const std::vector<Joints>& joints);
  void SetResponse(std::function<Joints(const Joints& last_command)> response);

  // Faults, each for one numbered call.
  void FailReadAt(int n, std::string why = "mock read fault");
  void FailWriteAt(int n, std::string why = "mock write fault");
  /// The Nth Read / Write blocks the caller for `d` before answering normally.
  void HangReadAt(int n, std::chrono::milliseconds d);
  void HangWriteAt(int n, std::chrono::milliseconds d);
  /// The Nth Read returns garbage (NaN in every joint, or 10 rad past the upper limit).
  void GarbageReadAt(int n, Garbage kind);
  /// The Nth EmergencyStop fails with `code` (the pose is then not known to hold).
  void FailEmergencyStopAt(int n, StatusCode code = StatusCode::kDisconnected,
                           std::string why = "mock emergency stop fault");

  /// Every command written, in order (including failed writes, marked in write_failed()).
  const std::vector<Joints>& writes() const { return writes_; }
  const std::vector<bool>& write_failed() const { return write_failed_; }
  int read_count() const { return reads_; }
  int write_count() const { return static_cast<int>(writes_.size()); }
  int estop_count() const { return estops_.load(); }
  const Joints& last_command() const { return last_command_; }

 private:
  struct Fault {
    int at = 0;  ///< 0 = none
    std::string why;
  };
  JointLimits limits_;
  Joints last_command_;
  std::deque<Joints> queued_;
  std::function<Joints(const Joints&)> response_;
  std::vector<Joints> writes_;
  std::vector<bool> write_failed_;
  int reads_ = 0;
  std::atomic<int> estops_{0};
  Fault read_fault_, write_fault_, estop_fault_;
  StatusCode estop_code_ = StatusCode::kDisconnected;
  int hang_read_at_ = 0, hang_write_at_ = 0;
  std::chrono::milliseconds hang_read_{0}, hang_write_{0};
  int garbage_at_ = 0;
  Garbage garbage_ = Garbage::kNaN;
};

}  // namespace bc::mock
