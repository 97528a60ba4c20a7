#pragma once
// The wrist webcam through OpenCV's VideoCapture (V4L2 for devices): always
// the newest frame, centre-cropped and area-resized to 64x64 RGB.
#include <chrono>
#include <memory>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

#include "engine/camera.hpp"

namespace cv {
class VideoCapture;
}

namespace bc::camera {

/// No such device, or no frame from it (setup: an exception).
struct CameraError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CameraOptions {
  /// A V4L2 index ("0"), a device path (/dev/video0, /dev/v4l/by-id/...) or a
  /// video file (for tests and replays: read in order, no frames dropped).
  std::string device = "0";
  /// A Grab that yields no frame by then is a fault (and, at open, an error).
  std::chrono::milliseconds frame_timeout{2000};
  /// Live sources: time spent draining frames the driver buffered while the
  /// loop was busy. A grab that returns faster than half a frame period came
  /// from the buffer; the first one that waits is fresh.
  std::chrono::milliseconds drain_budget{40};
};

/// Owns the capture; not copyable; not thread-safe.
class OpenCvCamera final : public Camera {
 public:
  /// Opens the device and grabs one frame. Throws CameraError naming the device.
  explicit OpenCvCamera(CameraOptions options);
  ~OpenCvCamera() override;
  OpenCvCamera(const OpenCvCamera&) = delete;
  OpenCvCamera& operator=(const OpenCvCamera&) = delete;

  /// The newest frame as 64x64 RGB. A fault when the source gives no frame in
  /// time (unplugged, end of a file). OpenCV's read can block up to its own
  /// backend timeout (V4L2: its select timeout): then the fault comes late.
  Status Grab(Frame& out) override;
  /// "camera 0 640x480 V4L2"
  std::string Describe() const override;

  int width() const { return width_; }    ///< native pixels
  int height() const { return height_; }  ///< native pixels
  /// The last native image (BGR), for hw check and previews.
  const cv::Mat& last_image() const { return image_; }

 private:
  Status GrabLatest();

  CameraOptions options_;
  std::unique_ptr<cv::VideoCapture> capture_;
  bool live_ = true;  // a camera, not a file
  int width_ = 0, height_ = 0;
  double frame_period_ms_ = 33.0;
  std::string backend_;
  cv::Mat image_, scratch_;
};

}  // namespace bc::camera
