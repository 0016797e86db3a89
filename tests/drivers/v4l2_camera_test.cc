#include "drivers/v4l2/v4l2_camera.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <numeric>
#include <thread>

#include "support/error_of.h"
#include "tests/drivers/support/camera_test_support.h"
#include "tests/drivers/support/v4l2_fake_device.h"

namespace robotd::drivers {
namespace v4l2_camera_test {
using ::robotd::test_support::ErrorOf;
using ::robotd::test_support::InOrder;

using fakes::FakeV4l2Device;
using fakes::FakeV4l2Luma;
using fakes::FakeV4l2Spec;
using ::testing::HasSubstr;

class V4l2CameraTest : public ::testing::Test {
 protected:
  void UseDevice(FakeV4l2Spec spec) { device_ = std::make_shared<FakeV4l2Device>(std::move(spec)); }
  std::unique_ptr<V4l2Camera> MakeCamera(V4l2CameraOptions options = {}) {
    return std::make_unique<V4l2Camera>(options, device_, device_->clock());
  }
  Seconds Now() const { return device_->clock()->Now(); }
  static uint8_t Luma(const Frame& frame) {
    return frame.image.channels() == 1 ? frame.image.at<uint8_t>(3, 3) : frame.image.at<cv::Vec3b>(3, 3)[1];
  }
  // Y in BT.601 video range as BGR gray.
  static int VideoRangeGray(uint8_t y) {
    return std::clamp(static_cast<int>(std::lround((y - 16) * 255.0 / 219)), 0, 255);
  }

  std::shared_ptr<FakeV4l2Device> device_ = std::make_shared<FakeV4l2Device>();
};

TEST_F(V4l2CameraTest, OpensInTheKernelExampleOrder) {
  auto camera = MakeCamera();
  camera->Open();
  EXPECT_TRUE(InOrder(device_->Calls(), {"open", "QUERYCAP", "G_FMT", "S_FMT", "G_PARM", "S_PARM", "REQBUFS",
                                         "QUERYBUF", "mmap", "QUERYBUF", "mmap", "QBUF", "QBUF", "STREAMON"}))
      << ::testing::PrintToString(device_->Calls());
  EXPECT_EQ(camera->BufferCount(), 4);
  EXPECT_EQ(device_->QueuedBuffers(), 4);
  EXPECT_EQ(device_->MappedBuffers(), 4);
  const CameraInfo info = camera->Info();
  EXPECT_EQ(info.width_px, 640);
  EXPECT_EQ(info.height_px, 480);
  EXPECT_EQ(info.rate_hz, 30);
  EXPECT_TRUE(camera->Health().connected);
  camera->Close();
  EXPECT_TRUE(InOrder(device_->Calls(), {"STREAMON", "STREAMOFF", "munmap", "REQBUFS", "close"}));
  EXPECT_EQ(device_->OpenDescriptors(), 0);
  EXPECT_EQ(device_->MappedBuffers(), 0);
  EXPECT_THROW(camera->Grab(Seconds(0.1)), DriverError);
}

TEST_F(V4l2CameraTest, UsesTheBufferCountTheDriverGrants) {
  FakeV4l2Spec spec;
  spec.min_buffers = 3;
  UseDevice(spec);
  V4l2CameraOptions options;
  options.buffers = 2;
  auto camera = MakeCamera(options);
  camera->Open();
  EXPECT_EQ(camera->BufferCount(), 3);
  EXPECT_EQ(device_->CountCalls("mmap"), 3);

  spec.min_buffers = 1;
  spec.max_buffers = 1;
  UseDevice(spec);
  EXPECT_THAT(ErrorOf([&] { MakeCamera()->Open(); }), HasSubstr("granted 1 buffers; 2 are needed"));
  EXPECT_EQ(device_->OpenDescriptors(), 0);  // cleaned up after the failed open
}

TEST_F(V4l2CameraTest, ReadsBackTheSizeTheDriverChose) {
  V4l2CameraOptions options;
  options.width_px = 800;
  options.height_px = 600;
  auto camera = MakeCamera(options);
  camera->Open();
  EXPECT_EQ(camera->Info().width_px, 640);
  EXPECT_EQ(camera->Info().height_px, 480);
  device_->Deliver(1);
  const auto frame = camera->Grab(Seconds(0.2));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->image.size(), cv::Size(640, 480));
  camera->Close();

  options.exact_size = true;
  EXPECT_THAT(ErrorOf([&] { MakeCamera(options)->Open(); }), HasSubstr("adjusted 800x600 to 640x480"));
}

TEST_F(V4l2CameraTest, AFormatTheCameraLacksIsAnErrorListingItsFormats) {
  V4l2CameraOptions options;
  options.pixel_format = V4l2PixelFormat::kUyvy;
  const std::string error = ErrorOf([&] { MakeCamera(options)->Open(); });
  EXPECT_THAT(error, HasSubstr("does not offer UYVY"));
  EXPECT_THAT(error, HasSubstr("it offers YUYV, MJPG"));
  EXPECT_EQ(device_->OpenDescriptors(), 0);
}

TEST_F(V4l2CameraTest, HonoursBytesPerLine) {
  FakeV4l2Spec spec;
  spec.line_padding = 64;
  UseDevice(spec);
  V4l2CameraOptions options;
  options.color = OutputColor::kGray;
  auto camera = MakeCamera(options);
  camera->Open();
  EXPECT_EQ(camera->BytesPerLine(), 640u * 2 + 64);
  device_->Deliver(1);
  const auto frame = camera->Grab(Seconds(0.2));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->image.at<uint8_t>(479, 639), FakeV4l2Luma(0));
  EXPECT_EQ(frame->image.at<uint8_t>(200, 0), FakeV4l2Luma(0));
}

TEST_F(V4l2CameraTest, ReadsBackTheFrameRate) {
  V4l2CameraOptions options;
  options.rate_hz = 20;
  auto camera = MakeCamera(options);
  camera->Open();
  EXPECT_EQ(camera->Info().rate_hz, 15);  // the nearest the driver has

  FakeV4l2Spec spec;
  spec.timeperframe = false;
  UseDevice(spec);
  auto fixed = MakeCamera();
  fixed->Open();
  EXPECT_EQ(device_->CountCalls("S_PARM"), 0);
  EXPECT_EQ(fixed->Info().rate_hz, 30);  // as asked; the driver cannot say
}

TEST_F(V4l2CameraTest, GrabReturnsTheNewestFrameAndRequeuesEveryBuffer) {
  auto camera = MakeCamera();
  camera->Open();
  device_->Deliver(3);
  const auto frame = camera->Grab(Seconds(0.2));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->image.type(), CV_8UC3);
  EXPECT_NEAR(Luma(*frame), VideoRangeGray(FakeV4l2Luma(2)), 1);
  EXPECT_EQ(frame->sequence, 3u);
  EXPECT_EQ(camera->FramesDrained(), 2u);
  EXPECT_EQ(device_->QueuedBuffers(), 4);
}

TEST_F(V4l2CameraTest, SequenceShowsFramesTheDriverDropped) {
  auto camera = MakeCamera();
  camera->Open();
  device_->Deliver(1);
  ASSERT_EQ(camera->Grab(Seconds(0.2))->sequence, 1u);
  device_->Deliver(10);  // 4 buffers: driver frames 1..4 kept, 5..10 lost
  auto frame = camera->Grab(Seconds(0.2));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->sequence, 5u);
  EXPECT_NEAR(Luma(*frame), VideoRangeGray(FakeV4l2Luma(4)), 1);
  device_->Deliver(1);  // driver frame 11
  frame = camera->Grab(Seconds(0.2));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->sequence, 12u);
}

TEST_F(V4l2CameraTest, TimestampsComeFromTheDriver) {
  auto camera = MakeCamera();
  camera->Open();
  device_->clock()->SleepFor(Seconds(0.4));
  const Seconds landed = Now();
  device_->Deliver(1);
  device_->clock()->SleepFor(Seconds(0.03));
  const auto frame = camera->Grab(Seconds(0.2));
  ASSERT_TRUE(frame);
  EXPECT_NEAR(frame->timestamp.count(), landed.count(), 1e-5);

  FakeV4l2Spec spec;
  spec.monotonic_timestamps = false;
  UseDevice(spec);
  auto unstamped = MakeCamera();
  unstamped->Open();
  device_->Deliver(1);
  device_->clock()->SleepFor(Seconds(0.03));
  const auto late = unstamped->Grab(Seconds(0.2));
  ASSERT_TRUE(late);
  EXPECT_NEAR(late->timestamp.count(), Now().count(), 1e-9);  // no driver time: when we got it
}

TEST_F(V4l2CameraTest, RetriesInterruptedCalls) {
  device_->FailNextIoctlsWithEintr(3);
  auto camera = MakeCamera();
  camera->Open();
  EXPECT_EQ(device_->CountCalls("EINTR"), 3);
  device_->FailNextSelectWithEintr();
  device_->SetAutoRate(30);
  EXPECT_TRUE(camera->Grab(Seconds(0.5)));
  device_->FailNextIoctlsWithEintr(2);  // hits the DQBUF/QBUF of the next grab
  EXPECT_TRUE(camera->Grab(Seconds(0.5)));
  EXPECT_TRUE(camera->Health().connected);
}

TEST_F(V4l2CameraTest, WaitsOutAnEmptyQueueWithSelectAndATimeout) {
  auto camera = MakeCamera();
  camera->Open();
  const Seconds start = Now();
  EXPECT_FALSE(camera->Grab(Seconds(0.3)));
  EXPECT_NEAR((Now() - start).count(), 0.3, 0.01);
  EXPECT_GE(device_->CountCalls("select"), 1);
  EXPECT_TRUE(camera->Health().connected);
}

TEST_F(V4l2CameraTest, ToleratesEioAndDropsBrokenOrShortBuffers) {
  auto camera = MakeCamera();
  camera->Open();
  device_->FailNextDequeueWithEio();
  device_->Deliver(1);
  EXPECT_TRUE(camera->Grab(Seconds(0.2)));
  device_->MarkNextFrameBroken();
  device_->Deliver(1);
  EXPECT_FALSE(camera->Grab(Seconds(0.2)));
  device_->MakeNextFrameShort();
  device_->Deliver(1);
  EXPECT_FALSE(camera->Grab(Seconds(0.2)));
  EXPECT_EQ(device_->QueuedBuffers(), 4);  // both went back to the driver
  device_->Deliver(1);
  EXPECT_TRUE(camera->Grab(Seconds(0.2)));
  EXPECT_EQ(camera->Health().errors, 0u);
}

TEST_F(V4l2CameraTest, AnUnpluggedCameraIsReportedAndReopenedOnceASecond) {
  auto camera = MakeCamera();
  camera->Open();
  device_->Unplug();
  EXPECT_THAT(ErrorOf([&] { camera->Grab(Seconds(0.1)); }), HasSubstr("No such device"));
  EXPECT_EQ(device_->OpenDescriptors(), 0);
  EXPECT_EQ(device_->MappedBuffers(), 0);
  EXPECT_FALSE(camera->Health().connected);
  const int opens = device_->CountCalls("open");
  const Seconds start = Now();
  while (Now() - start < Seconds(3.5)) EXPECT_FALSE(camera->Grab(Seconds(0.25)));
  EXPECT_EQ(device_->CountCalls("open") - opens, 3);
  EXPECT_THAT(camera->Health().last_error, HasSubstr("cannot open"));
  EXPECT_EQ(camera->Health().errors, 1u);
  device_->Replug();
  device_->SetAutoRate(30);
  std::optional<Frame> frame = fakes::GrabFirstFrame(*camera, 10);
  ASSERT_TRUE(frame);
  EXPECT_EQ(camera->Health().reconnects, 1u);
  EXPECT_TRUE(camera->Health().last_error.empty());
}

TEST_F(V4l2CameraTest, AStalledStreamIsReopened) {
  auto camera = MakeCamera();
  camera->Open();
  device_->Deliver(1);
  ASSERT_TRUE(camera->Grab(Seconds(0.2)));
  EXPECT_FALSE(camera->Grab(Seconds(1.5)));
  EXPECT_THAT(ErrorOf([&] { camera->Grab(Seconds(1.0)); }), HasSubstr("no frame for"));
  device_->SetAutoRate(30);
  std::optional<Frame> frame = fakes::GrabFirstFrame(*camera, 5);
  ASSERT_TRUE(frame);
  EXPECT_EQ(camera->Health().reconnects, 1u);
  EXPECT_GT(frame->sequence, 1u);
}

TEST_F(V4l2CameraTest, RefusesDevicesThatCannotStream) {
  V4l2CameraOptions missing;
  missing.device = "/dev/video9";
  EXPECT_THAT(ErrorOf([&] { MakeCamera(missing)->Open(); }),
              HasSubstr("v4l2 /dev/video9: cannot open: No such file"));
  FakeV4l2Spec spec;
  spec.device_caps = V4L2_CAP_VIDEO_CAPTURE;
  UseDevice(spec);
  EXPECT_THAT(ErrorOf([&] { MakeCamera()->Open(); }),
              HasSubstr("Fake UVC Camera does not support streaming I/O"));
  spec.device_caps = V4L2_CAP_STREAMING | V4L2_CAP_VIDEO_OUTPUT;
  UseDevice(spec);
  EXPECT_THAT(ErrorOf([&] { MakeCamera()->Open(); }), HasSubstr("is not a video capture device"));
  EXPECT_EQ(device_->OpenDescriptors(), 0);
}

TEST_F(V4l2CameraTest, DecodesMjpeg) {
  V4l2CameraOptions options;
  options.pixel_format = V4l2PixelFormat::kMjpeg;
  options.width_px = 320;
  options.height_px = 240;
  auto camera = MakeCamera(options);
  camera->Open();
  device_->Deliver(1);
  const auto frame = camera->Grab(Seconds(0.2));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->image.size(), cv::Size(320, 240));
  EXPECT_EQ(frame->image.type(), CV_8UC3);
  EXPECT_NEAR(Luma(*frame), FakeV4l2Luma(0), 3);
}

TEST_F(V4l2CameraTest, StreamsWhileOtherThreadsReadStatus) {
  device_->SetAutoRate(30);
  auto camera = MakeCamera();
  camera->Open();
  const std::vector<uint64_t> sequences = fakes::GrabWhileReadingStatus(*camera, 20, [&] {
    (void)camera->Health();
    (void)camera->Info();
    (void)camera->BufferCount();
    (void)camera->BytesPerLine();
  });
  EXPECT_EQ(sequences, fakes::SequencesFromOne(20));
}

TEST(V4l2CameraOptionsTest, ReadsTheConfiguration) {
  auto doc = ConfigDocument::Parse(R"(
[camera]
device = "/dev/video2"
width_px = 320
height_px = 240
pixel_format = "mjpeg"
rate_hz = 15
buffers = 6
exact_size = true
color = "gray"
yuv_range = "full"
libv4l2 = true
stall_timeout_s = 4
reconnect_interval_s = 2
)",
                                   "hardware.toml");
  const V4l2CameraOptions options = ReadV4l2CameraOptions(doc.Root().Section("camera"));
  doc.RejectUnknownKeys();
  EXPECT_EQ(options.device, "/dev/video2");
  EXPECT_EQ(options.width_px, 320);
  EXPECT_EQ(options.pixel_format, V4l2PixelFormat::kMjpeg);
  EXPECT_EQ(options.rate_hz, 15);
  EXPECT_EQ(options.buffers, 6);
  EXPECT_TRUE(options.exact_size);
  EXPECT_EQ(options.color, OutputColor::kGray);
  EXPECT_EQ(options.yuv_range, YuvRange::kFull);
  EXPECT_TRUE(options.use_libv4l2);
  EXPECT_EQ(options.stall_timeout.count(), 4);
  EXPECT_EQ(options.reconnect_interval.count(), 2);

  auto bad = [](const std::string& body) {
    auto d = ConfigDocument::Parse("[camera]\n" + body, "hardware.toml");
    return ErrorOf([&] { ReadV4l2CameraOptions(d.Root().Section("camera")); });
  };
  EXPECT_THAT(bad("pixel_format = \"h264\"\n"), HasSubstr("camera.pixel_format"));
  EXPECT_THAT(bad("width_px = 321\n"), HasSubstr("camera.width_px"));
  EXPECT_THAT(bad("buffers = 1\n"), HasSubstr("camera.buffers"));
  EXPECT_THAT(bad("device = \"\"\n"), HasSubstr("camera.device"));
}

TEST(V4l2NamesTest, FourCcText) {
  EXPECT_EQ(FourCcText(V4L2_PIX_FMT_YUYV), "YUYV");
  EXPECT_EQ(FourCcText(V4L2_PIX_FMT_MJPEG), "MJPG");
  EXPECT_EQ(FourCc(V4l2PixelFormat::kGrey), V4L2_PIX_FMT_GREY);
}

}  // namespace v4l2_camera_test
}  // namespace robotd::drivers
