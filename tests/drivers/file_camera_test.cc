#include "drivers/file/file_camera.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "drivers/driver_set.h"
#include "support/error_of.h"
#include "support/stepping_clock.h"

namespace robotd::drivers {
namespace file_camera_test {
namespace fs = std::filesystem;

using ::robotd::test_support::SteppingClock;

const cv::Scalar kColors[] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {255, 255, 0}, {0, 255, 255}};

class FileCameraTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(ROBOTD_BINARY_DIR) / "test_scratch" /
           ("file_camera_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Three solid-colour images whose names sort in replay order, plus files that must be skipped.
  fs::path WriteImageDirectory() {
    const fs::path images = dir_ / "images";
    fs::create_directories(images / "nested");
    for (int i = 0; i < 3; ++i) {
      cv::imwrite((images / ("frame_00" + std::to_string(i) + ".png")).string(),
                  cv::Mat(24, 32, CV_8UC3, kColors[i]));
    }
    std::ofstream(images / "notes.txt") << "not an image";
    cv::imwrite((images / "nested" / "frame_000.png").string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar(9, 9, 9)));
    return images;
  }

  fs::path WriteVideo(int frames) {
    const fs::path video = dir_ / "clip.avi";
    cv::VideoWriter writer(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(64, 48));
    EXPECT_TRUE(writer.isOpened());
    for (int i = 0; i < frames; ++i) writer.write(cv::Mat(48, 64, CV_8UC3, kColors[i % 5]));
    writer.release();
    return video;
  }

  static FileCameraOptions Options(const fs::path& path, double rate_hz, bool loop) {
    FileCameraOptions options;
    options.path = path;
    options.rate_hz = rate_hz;
    options.loop = loop;
    return options;
  }

  static bool LooksLike(const cv::Mat& image, const cv::Scalar& color) {
    const cv::Scalar mean = cv::mean(image);
    for (int c = 0; c < 3; ++c) {
      if (std::abs(mean[c] - color[c]) > 12) return false;
    }
    return true;
  }

  fs::path dir_;
  std::shared_ptr<SteppingClock> clock_ = std::make_shared<SteppingClock>();
};

TEST_F(FileCameraTest, ListsOnlyImagesInNameOrder) {
  const auto files = ListImageFiles(WriteImageDirectory());
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0].filename(), "frame_000.png");
  EXPECT_EQ(files[2].filename(), "frame_002.png");
}

TEST_F(FileCameraTest, ReplaysADirectoryAsFastAsConsumedThenEnds) {
  FileCamera camera(Options(WriteImageDirectory(), 0, false), clock_);
  camera.Open();
  EXPECT_EQ(camera.Info().width_px, 32);
  EXPECT_EQ(camera.Info().height_px, 24);
  for (int i = 0; i < 3; ++i) {
    const auto frame = camera.Grab(Seconds(0.1));
    ASSERT_TRUE(frame) << i;
    EXPECT_EQ(frame->sequence, static_cast<uint64_t>(i + 1));
    EXPECT_EQ(frame->image.type(), CV_8UC3);
    EXPECT_TRUE(LooksLike(frame->image, kColors[i])) << i;
  }
  const Seconds before = clock_->Now();
  EXPECT_FALSE(camera.Grab(Seconds(0.25)));
  EXPECT_DOUBLE_EQ((clock_->Now() - before).count(), 0.25);  // waited out the timeout, no spinning
  EXPECT_FALSE(camera.Grab(Seconds(0.1)));
  EXPECT_TRUE(camera.Health().connected);
}

TEST_F(FileCameraTest, LoopsWithIncreasingSequence) {
  FileCamera camera(Options(WriteImageDirectory(), 0, true), clock_);
  camera.Open();
  for (int i = 0; i < 7; ++i) {
    const auto frame = camera.Grab(Seconds(0.1));
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->sequence, static_cast<uint64_t>(i + 1));
    EXPECT_TRUE(LooksLike(frame->image, kColors[i % 3])) << i;
  }
}

TEST_F(FileCameraTest, AtASetRateSkipsFramesNobodyGrabbed) {
  FileCamera camera(Options(WriteImageDirectory(), 10, true), clock_);
  camera.Open();
  auto frame = camera.Grab(Seconds(1));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->sequence, 1u);
  EXPECT_DOUBLE_EQ(frame->timestamp.count(), 0.0);
  // The next frame is due at 0.1 s: a shorter timeout returns nothing.
  EXPECT_FALSE(camera.Grab(Seconds(0.05)));
  frame = camera.Grab(Seconds(1));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->sequence, 2u);
  EXPECT_NEAR(frame->timestamp.count(), 0.1, 1e-9);
  EXPECT_NEAR(clock_->Now().count(), 0.1, 1e-9);
  // The consumer stalls until 0.35 s: frame 3 (0.2 s) is gone; frame 4 (0.3 s) is the newest.
  clock_->Advance(Seconds(0.25));
  frame = camera.Grab(Seconds(1));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->sequence, 4u);
  EXPECT_NEAR(frame->timestamp.count(), 0.3, 1e-9);
  EXPECT_NEAR(clock_->Now().count(), 0.35, 1e-9);  // returned at once
  EXPECT_TRUE(LooksLike(frame->image, kColors[3 % 3]));
}

TEST_F(FileCameraTest, ReplaysAVideoAndLoopsIt) {
  FileCamera camera(Options(WriteVideo(5), 0, true), clock_);
  camera.Open();
  EXPECT_EQ(camera.Info().width_px, 64);
  for (int i = 0; i < 12; ++i) {
    const auto frame = camera.Grab(Seconds(0.1));
    ASSERT_TRUE(frame) << i;
    EXPECT_EQ(frame->sequence, static_cast<uint64_t>(i + 1));
    EXPECT_TRUE(LooksLike(frame->image, kColors[i % 5])) << i << " mean " << cv::mean(frame->image);
  }
}

TEST_F(FileCameraTest, VideoAtASetRateSkipsAndEnds) {
  FileCamera camera(Options(WriteVideo(5), 10, false), clock_);
  camera.Open();
  ASSERT_TRUE(camera.Grab(Seconds(1)));
  clock_->Advance(Seconds(0.3));  // frames 2..3 missed; index 3 is due now
  auto frame = camera.Grab(Seconds(1));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->sequence, 4u);
  EXPECT_TRUE(LooksLike(frame->image, kColors[3]));
  frame = camera.Grab(Seconds(1));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->sequence, 5u);
  EXPECT_FALSE(camera.Grab(Seconds(1)));
}

TEST_F(FileCameraTest, ReplaysOpenCvSamplePhotosResizedToGray) {
  FileCameraOptions options = Options(ROBOTD_OPENCV_DATA_DIR, 0, false);
  options.width_px = 320;
  options.height_px = 240;
  options.color = OutputColor::kGray;
  FileCamera camera(options, clock_);
  camera.Open();
  EXPECT_EQ(camera.Info().width_px, 320);
  for (int i = 0; i < 5; ++i) {
    const auto frame = camera.Grab(Seconds(0.1));
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->image.size(), cv::Size(320, 240));
    EXPECT_EQ(frame->image.type(), CV_8UC1);
  }
}

TEST_F(FileCameraTest, ReplaysAnOpenCvSampleVideo) {
  const fs::path video = fs::path(ROBOTD_OPENCV_DATA_DIR) / "Megamind.avi";
  if (!fs::exists(video)) GTEST_SKIP() << video << " missing (opencv-doc not installed)";
  FileCamera camera(Options(video, 0, false), clock_);
  camera.Open();
  const CameraInfo info = camera.Info();
  EXPECT_GT(info.width_px, 0);
  cv::Mat previous;
  for (int i = 0; i < 4; ++i) {
    const auto frame = camera.Grab(Seconds(0.1));
    ASSERT_TRUE(frame);
    EXPECT_EQ(frame->image.cols, info.width_px);
    EXPECT_EQ(frame->image.rows, info.height_px);
    if (!previous.empty()) {
      EXPECT_NE(previous.data, frame->image.data);  // each frame owns its pixels
    }
    previous = frame->image;
  }
}

TEST_F(FileCameraTest, AnUndecodableFileIsReportedAndSkipped) {
  const fs::path images = WriteImageDirectory();
  std::ofstream(images / "frame_001b.png") << "garbage, not a PNG";
  FileCamera camera(Options(images, 0, false), clock_);
  camera.Open();
  ASSERT_TRUE(camera.Grab(Seconds(0.1)));
  ASSERT_TRUE(camera.Grab(Seconds(0.1)));
  EXPECT_THAT(::robotd::test_support::ErrorOf<DriverError>([&] { camera.Grab(Seconds(0.1)); }),
              ::testing::HasSubstr("frame_001b.png"));
  EXPECT_EQ(camera.Health().errors, 1u);
  const auto frame = camera.Grab(Seconds(0.1));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->sequence, 4u);
  EXPECT_TRUE(LooksLike(frame->image, kColors[2]));
}

TEST_F(FileCameraTest, NothingToReplayIsAnError) {
  FileCamera missing(Options(dir_ / "nope", 0, false), clock_);
  EXPECT_THROW(missing.Open(), DriverError);
  FileCamera empty(Options(dir_, 0, false), clock_);
  EXPECT_THROW(empty.Open(), DriverError);
  std::ofstream(dir_ / "fake.avi") << "not a video";
  FileCamera bad_video(Options(dir_ / "fake.avi", 0, false), clock_);
  EXPECT_THROW(bad_video.Open(), DriverError);
  EXPECT_THROW(bad_video.Grab(Seconds(0.1)), DriverError);  // never opened
}

TEST_F(FileCameraTest, HealthAndInfoAreSafeWhileGrabbing) {
  FileCamera camera(Options(WriteImageDirectory(), 0, true), std::make_shared<SteppingClock>());
  camera.Open();
  std::atomic<bool> done{false};
  std::thread reader([&] {
    while (!done) {
      EXPECT_TRUE(camera.Health().connected);
      EXPECT_EQ(camera.Info().width_px, 32);
    }
  });
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(camera.Grab(Seconds(0.1)));
  done = true;
  reader.join();
  camera.Close();
  EXPECT_FALSE(camera.Health().connected);
}

TEST(FileCameraOptionsTest, ReadsAndValidatesConfig) {
  auto doc = ConfigDocument::Parse(
      "[camera]\npath = \"/data/run1\"\nrate_hz = 0\nloop = true\ncolor = \"gray\"\nwidth_px = 320\n"
      "height_px = 240\n",
      "test.toml");
  const FileCameraOptions options = ReadFileCameraOptions(doc.Root().Section("camera"));
  EXPECT_EQ(options.path, "/data/run1");
  EXPECT_EQ(options.rate_hz, 0);
  EXPECT_TRUE(options.loop);
  EXPECT_EQ(options.color, OutputColor::kGray);
  EXPECT_EQ(options.width_px, 320);
  doc.RejectUnknownKeys();

  auto no_path = ConfigDocument::Parse("[camera]\nrate_hz = 5\n", "test.toml");
  EXPECT_THROW(ReadFileCameraOptions(no_path.Root().Section("camera")), ConfigError);
  auto half_size = ConfigDocument::Parse("[camera]\npath = \"x\"\nwidth_px = 320\n", "test.toml");
  EXPECT_THAT(::robotd::test_support::ErrorOf<ConfigError>(
                  [&] { ReadFileCameraOptions(half_size.Root().Section("camera")); }),
              ::testing::HasSubstr("camera.height_px"));
}

}  // namespace file_camera_test
}  // namespace robotd::drivers

namespace robotd::drivers {
namespace file_camera_test {

TEST(CameraFactoryTest, BuildsTheCameraDriversFromConfigWithoutTouchingDevices) {
  for (const std::string name : {"iidc", "v4l2", "file"}) {
    EXPECT_NE(std::find(CameraDriverNames().begin(), CameraDriverNames().end(), name),
              CameraDriverNames().end());
  }
  auto file =
      ConfigDocument::Parse("[camera]\ndriver = \"file\"\npath = \"/no/such/dataset\"\n", "robotd.toml");
  EXPECT_EQ(MakeDrivers(file.Root()).camera->Kind(), "file");
  auto iidc = ConfigDocument::Parse("[camera]\ndriver = \"iidc\"\nrate_hz = 15\n", "robotd.toml");
  EXPECT_EQ(MakeDrivers(iidc.Root()).camera->Kind(), "iidc");
  auto v4l2 = ConfigDocument::Parse("[camera]\ndriver = \"v4l2\"\ndevice = \"/dev/video7\"\n", "robotd.toml");
  DriverSet set = MakeDrivers(v4l2.Root());
  EXPECT_EQ(set.camera->Kind(), "v4l2");
  EXPECT_EQ(set.camera->Info().width_px, 640);
  auto bad = ConfigDocument::Parse("[camera]\ndriver = \"iidc\"\nrate_hz = 29\n", "robotd.toml");
  EXPECT_THAT(
      ::robotd::test_support::ErrorOf<ConfigError>([&] { MakeDrivers(bad.Root()); }),
      ::testing::AllOf(::testing::HasSubstr("robotd.toml:3"), ::testing::HasSubstr("camera.rate_hz")));
}

}  // namespace file_camera_test
}  // namespace robotd::drivers
