#pragma once
// A scriptable Camera for loop tests: frame N (1-based) is a solid frame
// whose first byte encodes N (mod 256), so a test can tell which grab a
// stored frame came from; faults and hangs are injected like MockArm's.
#include <chrono>
#include <string>
#include <utility>

#include "engine/camera.hpp"

namespace bc::mock {

class MockCamera final : public bc::Camera {
 public:
  Status Grab(Frame& out) override;
  std::string Describe() const override { return "mock camera"; }

  void FailGrabAt(int n, std::string why = "mock camera fault") {
    fail_at_ = n;
    why_ = std::move(why);
  }
  void HangGrabAt(int n, std::chrono::milliseconds d) {
    hang_at_ = n;
    hang_ = d;
  }
  int grab_count() const { return grabs_; }
  /// The frame the Nth grab returns.
  static Frame FrameFor(int n);

 private:
  int grabs_ = 0;
  int fail_at_ = 0;
  std::string why_;
  int hang_at_ = 0;
  std::chrono::milliseconds hang_{0};
};

}  // namespace bc::mock
