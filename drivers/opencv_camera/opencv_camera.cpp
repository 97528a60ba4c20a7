#include "drivers/opencv_camera/opencv_camera.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <opencv2/videoio.hpp>

#include "drivers/opencv_camera/frame_crop.hpp"

namespace bc::camera {
namespace {

using Clock = std::chrono::steady_clock;

bool IsIndex(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

}  // namespace

OpenCvCamera::OpenCvCamera(CameraOptions options)
    : options_(std::move(options)), capture_(std::make_unique<cv::VideoCapture>()) {
  const std::string who = "camera " + options_.device;
  std::error_code ec;
  const bool is_file =
      !IsIndex(options_.device) && std::filesystem::is_regular_file(options_.device, ec);
  live_ = !is_file;
  if (IsIndex(options_.device)) {
    capture_->open(std::stoi(options_.device), cv::CAP_V4L2);
  } else if (is_file) {
    capture_->open(options_.device, cv::CAP_ANY);
  } else {
    if (!std::filesystem::exists(options_.device, ec)) {
      throw CameraError(who + ": no such device");
    }
    capture_->open(options_.device, cv::CAP_V4L2);
  }
  if (!capture_->isOpened()) {
    throw CameraError(who + ": cannot open (no V4L2 device there, or it is busy)");
  }
  // One buffer: the driver keeps at most one stale frame (not every backend honours it).
  capture_->set(cv::CAP_PROP_BUFFERSIZE, 1);
  backend_ = capture_->getBackendName();
  const double fps = capture_->get(cv::CAP_PROP_FPS);
  if (fps > 1.0 && fps < 1000.0) frame_period_ms_ = 1000.0 / fps;
  if (Status s = GrabLatest(); !s) throw CameraError(s.what());
  width_ = image_.cols;
  height_ = image_.rows;
}

OpenCvCamera::~OpenCvCamera() = default;

Status OpenCvCamera::GrabLatest() {
  const auto start = Clock::now();
  if (live_) {
    // Frames that come back at once were waiting in the driver's queue: skip
    // them until one has to be waited for (fresh) or the budget is spent.
    while (Ms(Clock::now() - start) < options_.drain_budget.count()) {
      const auto t0 = Clock::now();
      if (!capture_->grab()) break;
      if (Ms(Clock::now() - t0) > 0.5 * frame_period_ms_) break;
    }
  } else if (!capture_->grab()) {
    return Status::Fault("camera " + options_.device + ": no frame (end of stream)");
  }
  if (!capture_->retrieve(image_) || image_.empty()) {
    // A live grab that failed above lands here: try one fresh frame.
    if (!live_ || !capture_->read(image_) || image_.empty()) {
      return Status::Fault("camera " + options_.device + ": no frame (unplugged or stalled)");
    }
  }
  if (Ms(Clock::now() - start) > options_.frame_timeout.count()) {
    return Status::Fault("camera " + options_.device + ": no frame within " +
                         std::to_string(options_.frame_timeout.count()) + " ms");
  }
  return Status::Ok();
}

Status OpenCvCamera::Grab(Frame& out) {
  if (Status s = GrabLatest(); !s) return s;
  if (image_.type() != CV_8UC3 && image_.type() != CV_8UC1) {
    return Status::Fault("camera " + options_.device + ": unexpected pixel format");
  }
  CropResizeToFrame(image_, out, scratch_);
  return Status::Ok();
}

std::string OpenCvCamera::Describe() const {
  std::string d = "camera ";
  d += options_.device;
  d += ' ';
  d += std::to_string(width_);
  d += 'x';
  d += std::to_string(height_);
  d += ' ';
  d += backend_;
  return d;
}

}  // namespace bc::camera
