#include "drivers/mock/mock_camera.hpp"

#include <thread>

namespace bc::mock {

Frame MockCamera::FrameFor(int n) {
  Frame f;
  f.rgb.fill(static_cast<std::uint8_t>(128));
  f.rgb[0] = static_cast<std::uint8_t>(n & 0xff);
  return f;
}

Status MockCamera::Grab(Frame& out) {
  const int n = ++grabs_;
  if (n == hang_at_) std::this_thread::sleep_for(hang_);
  if (n == fail_at_) return Status::Fault(why_);
  out = FrameFor(n);
  return Status::Ok();
}

}  // namespace bc::mock
