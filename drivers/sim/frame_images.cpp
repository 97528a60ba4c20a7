#include "drivers/sim/frame_images.hpp"

#include <algorithm>
#include <cstdint>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace bc::sim {
namespace {

cv::Mat ToBgr(const Frame& frame, int scale) {
  // cv::Mat over the frame's bytes: no copy until the colour conversion.
  const cv::Mat rgb(kFrameSide, kFrameSide, CV_8UC3, const_cast<std::uint8_t*>(frame.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::Mat big;
  cv::resize(bgr, big, cv::Size(), scale, scale, cv::INTER_NEAREST);
  return big;
}

void Write(const std::string& path, const cv::Mat& img) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot write " + path + ": " + e.what());
  }
  if (!ok) throw std::runtime_error("cannot write " + path);
}

std::vector<std::uint8_t> Encode(const cv::Mat& img) {
  std::vector<std::uint8_t> png;
  bool ok = false;
  try {
    ok = cv::imencode(".png", img, png);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(std::string("cannot encode a PNG: ") + e.what());
  }
  if (!ok) throw std::runtime_error("cannot encode a PNG");
  return png;
}

cv::Mat ContactSheet(const std::vector<Frame>& frames, int every_k) {
  const int k = std::max(1, every_k);
  constexpr int kScale = 3, kCols = 8, kGap = 4, kLabel = 14;
  const int tile = kFrameSide * kScale;
  const int count = (static_cast<int>(frames.size()) + k - 1) / k;
  const int cols = std::min(kCols, count);
  const int rows = (count + kCols - 1) / kCols;
  cv::Mat sheet(rows * (tile + kLabel + kGap) + kGap, cols * (tile + kGap) + kGap, CV_8UC3,
                cv::Scalar(40, 40, 40));
  for (int n = 0; n < count; ++n) {
    const int index = n * k;
    const int x = kGap + (n % kCols) * (tile + kGap);
    const int y = kGap + (n / kCols) * (tile + kLabel + kGap);
    ToBgr(frames[index], kScale).copyTo(sheet(cv::Rect(x, y + kLabel, tile, tile)));
    cv::putText(sheet, std::to_string(index), cv::Point(x + 2, y + kLabel - 3),
                cv::FONT_HERSHEY_PLAIN, 0.9, cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
  }
  return sheet;
}

}  // namespace

void WriteFramePng(const Frame& frame, const std::string& path, int scale) {
  Write(path, ToBgr(frame, std::max(1, scale)));
}

void WriteContactSheet(const std::vector<Frame>& frames, int every_k, const std::string& path) {
  if (frames.empty()) throw std::runtime_error("no frames for contact sheet " + path);
  Write(path, ContactSheet(frames, every_k));
}

std::vector<std::uint8_t> EncodeFramePng(const Frame& frame, int scale) {
  return Encode(ToBgr(frame, std::max(1, scale)));
}

std::vector<std::uint8_t> EncodeContactSheet(const std::vector<Frame>& frames, int every_k) {
  if (frames.empty()) throw std::runtime_error("no frames for a contact sheet");
  return Encode(ContactSheet(frames, every_k));
}

}  // namespace bc::sim
