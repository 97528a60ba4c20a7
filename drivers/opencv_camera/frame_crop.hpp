#pragma once
// The wrist camera's image -> the station's Frame: centre-crop to a square,
// area-resize to 64x64, BGR -> RGB. Pure, so it is tested on synthetic images.
#include <opencv2/core.hpp>

#include "engine/types.hpp"

namespace bc::camera {

/// `image` is 8-bit BGR (CV_8UC3) or grey (CV_8UC1), any size >= 1x1. The
/// central min(w, h) square is resized with INTER_AREA (an average over each
/// output pixel's footprint, so no aliasing) and written to `out` as RGB HWC.
/// `scratch` holds the resized image between calls (allocated once per size).
/// Throws std::invalid_argument for an empty image or another pixel type.
void CropResizeToFrame(const cv::Mat& image, Frame& out, cv::Mat& scratch);

}  // namespace bc::camera
