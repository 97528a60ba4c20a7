#include "drivers/mock/mock_teleop.hpp"

namespace bc::mock {

Status MockTeleop::Poll(TeleopCommand& out) {
  const int n = ++polls_;
  if (n == fail_at_) return Status::Fault(why_);
  if (script_.empty()) {
    out = after_;
  } else {
    out = script_.front();
    script_.pop_front();
  }
  return Status::Ok();
}

}  // namespace bc::mock
