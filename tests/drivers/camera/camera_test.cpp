#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "drivers/opencv_camera/frame_crop.hpp"
#include "drivers/opencv_camera/opencv_camera.hpp"

namespace bc::camera {
namespace {

const cv::Scalar kBgrRed(0, 0, 255), kBgrGreen(0, 255, 0), kBgrBlue(255, 0, 0);

TEST(CameraFrame, CentreCropDropsTheSidesOfAWideImage) {
  // 640x480: the outer 80 columns each side are cut by the square crop.
  cv::Mat img(480, 640, CV_8UC3, kBgrGreen);
  img(cv::Rect(0, 0, 80, 480)).setTo(kBgrRed);
  img(cv::Rect(560, 0, 80, 480)).setTo(kBgrBlue);
  Frame f;
  cv::Mat scratch;
  CropResizeToFrame(img, f, scratch);
  for (int r = 0; r < kFrameSide; r += 7) {
    for (int c = 0; c < kFrameSide; c += 7) {
      const std::uint8_t* p = f.Pixel(r, c);
      ASSERT_EQ(p[0], 0);
      ASSERT_EQ(p[1], 255);
      ASSERT_EQ(p[2], 0);
    }
  }
}

TEST(CameraFrame, QuadrantsKeepTheirPlaceAndBecomeRgb) {
  cv::Mat img(200, 300, CV_8UC3, cv::Scalar(255, 255, 255));  // wider than tall
  // The square is columns 50..249; its top-left quadrant red (BGR 0,0,255).
  img(cv::Rect(50, 0, 100, 100)).setTo(kBgrRed);
  img(cv::Rect(150, 100, 100, 100)).setTo(kBgrBlue);
  Frame f;
  cv::Mat scratch;
  CropResizeToFrame(img, f, scratch);
  EXPECT_EQ(f.Pixel(0, 0)[0], 255);  // red in R
  EXPECT_EQ(f.Pixel(0, 0)[2], 0);
  EXPECT_EQ(f.Pixel(63, 63)[2], 255);  // blue in B
  EXPECT_EQ(f.Pixel(63, 63)[0], 0);
  EXPECT_EQ(f.Pixel(0, 63)[1], 255);  // white elsewhere
}

TEST(CameraFrame, AreaResizeAveragesFinePatterns) {
  // One-pixel black/white stripes at 4x the output: each output pixel averages
  // two of each, where nearest-neighbour would alias to pure black or white.
  cv::Mat img(256, 256, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int c = 0; c < 256; c += 2) img.col(c).setTo(cv::Scalar(255, 255, 255));
  Frame f;
  cv::Mat scratch;
  CropResizeToFrame(img, f, scratch);
  EXPECT_NEAR(f.Pixel(10, 10)[0], 128, 1);
}

TEST(CameraFrame, GreyImagesBecomeRgbAndBadInputThrows) {
  cv::Mat grey(64, 64, CV_8UC1, cv::Scalar(77));
  Frame f;
  cv::Mat scratch;
  CropResizeToFrame(grey, f, scratch);
  EXPECT_EQ(f.Pixel(5, 5)[0], 77);
  EXPECT_EQ(f.Pixel(5, 5)[2], 77);
  EXPECT_THROW(CropResizeToFrame(cv::Mat(), f, scratch), std::invalid_argument);
  EXPECT_THROW(CropResizeToFrame(cv::Mat(8, 8, CV_32FC3), f, scratch), std::invalid_argument);
}

TEST(CameraDevice, MissingDeviceIsAClearError) {
  try {
    OpenCvCamera cam(CameraOptions{.device = "/nonexistent/video9"});
    FAIL();
  } catch (const CameraError& e) {
    EXPECT_EQ(std::string(e.what()), "camera /nonexistent/video9: no such device");
  }
}

class CameraVideoFile : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ =
        (std::filesystem::temp_directory_path() / ("bc-cam-" + std::to_string(::getpid()) + ".avi"))
            .string();
    cv::VideoWriter w(path_, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(320, 240));
    if (!w.isOpened()) GTEST_SKIP() << "this OpenCV cannot write MJPG .avi";
    const cv::Scalar colours[] = {kBgrRed, kBgrGreen, kBgrBlue};
    for (const cv::Scalar& c : colours) {
      cv::Mat img(240, 320, CV_8UC3, cv::Scalar(255, 255, 255));
      img(cv::Rect(40, 0, 240, 240)).setTo(c);  // the centre square only
      w.write(img);
    }
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::string path_;
};

TEST_F(CameraVideoFile, FramesComeInOrderCroppedAndRgbThenEndIsAFault) {
  OpenCvCamera cam(CameraOptions{.device = path_});  // reads frame 0 to check the source
  EXPECT_EQ(cam.width(), 320);
  EXPECT_EQ(cam.height(), 240);
  EXPECT_NE(cam.Describe().find("320x240"), std::string::npos);
  Frame f;
  ASSERT_TRUE(cam.Grab(f));  // frame 1: green
  EXPECT_GT(f.Pixel(32, 32)[1], 200);
  EXPECT_LT(f.Pixel(32, 32)[0], 60);
  EXPECT_LT(f.Pixel(2, 2)[0], 60);  // the white margins were cropped away
  ASSERT_TRUE(cam.Grab(f));         // frame 2: blue, now R G B order
  EXPECT_GT(f.Pixel(32, 32)[2], 200);
  EXPECT_LT(f.Pixel(32, 32)[0], 60);
  const Status end = cam.Grab(f);
  ASSERT_FALSE(end);
  EXPECT_NE(end.what().find("no frame"), std::string::npos) << end.what();
}

}  // namespace
}  // namespace bc::camera
