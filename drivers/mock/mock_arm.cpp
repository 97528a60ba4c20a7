#include "drivers/mock/mock_arm.hpp"

#include <limits>
#include <thread>
#include <utility>

namespace bc::mock {

MockArm::MockArm(const Joints& initial, const JointLimits& limits)
    : limits_(limits), last_command_(initial) {
  writes_.reserve(1024);
  write_failed_.reserve(1024);
}

void MockArm::QueueReads(const std::vector<Joints>& joints) {
  queued_.insert(queued_.end(), joints.begin(), joints.end());
}

void MockArm::SetResponse(std::function<Joints(const Joints&)> response) {
  response_ = std::move(response);
}

void MockArm::FailReadAt(int n, std::string why) { read_fault_ = {n, std::move(why)}; }
void MockArm::FailWriteAt(int n, std::string why) { write_fault_ = {n, std::move(why)}; }
void MockArm::HangReadAt(int n, std::chrono::milliseconds d) {
  hang_read_at_ = n;
  hang_read_ = d;
}
void MockArm::HangWriteAt(int n, std::chrono::milliseconds d) {
  hang_write_at_ = n;
  hang_write_ = d;
}
void MockArm::FailEmergencyStopAt(int n, StatusCode code, std::string why) {
  estop_fault_ = {n, std::move(why)};
  estop_code_ = code;
}
void MockArm::GarbageReadAt(int n, Garbage kind) {
  garbage_at_ = n;
  garbage_ = kind;
}

Status MockArm::Read(Joints& out) {
  const int n = ++reads_;
  if (n == hang_read_at_) std::this_thread::sleep_for(hang_read_);
  if (n == read_fault_.at) return Status::Fault(read_fault_.why);
  if (n == garbage_at_) {
    for (int j = 0; j < kJointCount; ++j) {
      out[j] = garbage_ == Garbage::kNaN ? std::numeric_limits<double>::quiet_NaN()
                                         : limits_.hi[j] + 10.0;
    }
    return Status::Ok();
  }
  if (!queued_.empty()) {
    out = queued_.front();
    queued_.pop_front();
  } else if (response_) {
    out = response_(last_command_);
  } else {
    out = last_command_;
  }
  return Status::Ok();
}

Status MockArm::Write(const Joints& target) {
  const int n = static_cast<int>(writes_.size()) + 1;
  if (n == hang_write_at_) std::this_thread::sleep_for(hang_write_);
  writes_.push_back(target);
  const bool fail = n == write_fault_.at;
  write_failed_.push_back(fail);
  if (fail) return Status::Fault(write_fault_.why);
  last_command_ = target;
  return Status::Ok();
}

Status MockArm::EmergencyStop() {
  const int n = estops_.fetch_add(1) + 1;
  if (n == estop_fault_.at) return Status::Fault(estop_code_, estop_fault_.why);
  return Status::Ok();
}

}  // namespace bc::mock
