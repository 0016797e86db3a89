// Options built in code are checked by the constructor that takes them, with a message naming the
// struct and the field; the config readers keep their file:line:key messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "drivers/file/file_camera.h"
#include "drivers/iidc/iidc_camera.h"
#include "drivers/p2os/p2os_base.h"
#include "drivers/pattern/pattern_camera.h"
#include "drivers/ptu46/ptu46_pan_tilt.h"
#include "drivers/sim/renderer.h"
#include "drivers/sim/sim_camera.h"
#include "drivers/v4l2/v4l2_camera.h"
#include "support/error_of.h"

namespace robotd::drivers {
namespace driver_options_check_test {

using test_support::ErrorOf;
using ::testing::HasSubstr;

std::string CheckError(const std::function<void()>& build) { return ErrorOf<std::invalid_argument>(build); }

TEST(DriverOptionsCheckTest, ConstructorsRejectOptionsOutOfRange) {
  PatternCameraOptions pattern;
  pattern.rate_hz = 0;
  EXPECT_EQ(CheckError([&] {
              PatternCamera{pattern, MakeSteadyClock()};
            }),
            "PatternCameraOptions.rate_hz: must be in [0.1, 1000], got 0");
  FileCameraOptions file;
  EXPECT_EQ(CheckError([&] {
              FileCamera{file, MakeSteadyClock()};
            }),
            "FileCameraOptions.path: must not be empty");
  V4l2CameraOptions v4l2;
  v4l2.buffers = 1;
  EXPECT_THAT(CheckError([&] {
                V4l2Camera{v4l2, nullptr, MakeSteadyClock()};
              }),
              HasSubstr("V4l2CameraOptions.buffers"));
  IidcCameraOptions iidc;
  iidc.iso_speed_mbps = 300;
  EXPECT_THAT(CheckError([&] {
                IidcCamera{iidc, MakeLibdc1394Bus, MakeSteadyClock()};
              }),
              HasSubstr("IidcCameraOptions.iso_speed_mbps"));
  Ptu46Options ptu;
  ptu.serial.path = "/dev/ttyUSB0";
  ptu.completion_time_factor = 0.5;
  EXPECT_EQ(CheckError([&] { Ptu46PanTilt{ptu}; }),
            "Ptu46Options.completion_time_factor: must be in [1, 100], got 0.5");
  ptu = Ptu46Options{};
  EXPECT_EQ(CheckError([&] { Ptu46PanTilt{ptu}; }), "SerialPortOptions.path: must not be empty");
  P2osOptions base;
  base.serial.path = "/dev/ttyUSB1";
  base.keepalive_period = Seconds(0.8);  // the robot's watchdog would stop it
  EXPECT_THAT(CheckError([&] {
                P2osBase{base, MakeSteadyClock()};
              }),
              HasSubstr("P2osOptions.keepalive_period"));
  base.keepalive_period = Seconds(0.25);
  base.subclass = "p3dx";
  EXPECT_THAT(CheckError([&] { P2osBase{base, MakeSteadyClock()}; }), HasSubstr("P2osOptions.subclass"));
}

TEST(DriverOptionsCheckTest, DefaultsPassTheirOwnChecks) {
  EXPECT_NO_THROW(PatternCameraOptions{}.Check());
  EXPECT_NO_THROW(IidcCameraOptions{}.Check());
  EXPECT_NO_THROW(V4l2CameraOptions{}.Check());
  Ptu46Options ptu;
  ptu.serial.path = "/dev/ttyUSB0";
  EXPECT_NO_THROW(ptu.Check());
  P2osOptions base;
  base.serial.path = "/dev/ttyUSB1";
  EXPECT_NO_THROW(base.Check());
  EXPECT_NO_THROW(sim::RenderOptions{}.Check());
}

TEST(DriverOptionsCheckTest, TheRendererRefusesItsOptions) {
  const sim::World world;
  sim::RenderOptions render;
  render.width_px = 4;
  EXPECT_EQ(CheckError([&] { sim::RenderView(world, {}, render); }),
            "RenderOptions.width_px: must be in [8, 8192], got 4");
  render = {};
  render.principal_x_px = 700;  // outside a 640 px image
  EXPECT_THAT(CheckError([&] { sim::RenderView(world, {}, render); }),
              HasSubstr("RenderOptions.principal_x_px"));
  // The simulated camera checks the render options it carries.
  sim::SimCameraOptions camera;
  camera.render.brightness = -1;
  EXPECT_EQ(CheckError([&] { camera.Check(); }), "RenderOptions.brightness: must be in [0, 100], got -1");
}

}  // namespace driver_options_check_test
}  // namespace robotd::drivers
