#include "drivers/opencv_camera/frame_crop.hpp"

#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace bc::camera {

void CropResizeToFrame(const cv::Mat& image, Frame& out, cv::Mat& scratch) {
  if (image.empty()) throw std::invalid_argument("camera: empty image");
  if (image.type() != CV_8UC3 && image.type() != CV_8UC1) {
    throw std::invalid_argument("camera: expected 8-bit BGR or grey pixels");
  }
  const int side = std::min(image.cols, image.rows);
  const cv::Rect square((image.cols - side) / 2, (image.rows - side) / 2, side, side);
  cv::resize(image(square), scratch, cv::Size(kFrameSide, kFrameSide), 0, 0, cv::INTER_AREA);
  // Write straight into the Frame's bytes: no copy, no allocation.
  cv::Mat rgb(kFrameSide, kFrameSide, CV_8UC3, out.rgb.data());
  cv::cvtColor(scratch, rgb, image.channels() == 3 ? cv::COLOR_BGR2RGB : cv::COLOR_GRAY2RGB);
}

}  // namespace bc::camera
