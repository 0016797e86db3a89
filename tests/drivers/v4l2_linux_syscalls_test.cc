#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>

#include "drivers/v4l2/v4l2_camera.h"
#include "drivers/v4l2/v4l2_syscalls.h"
#include "support/error_of.h"

namespace robotd::drivers {
namespace v4l2_linux_syscalls_test {
using ::robotd::test_support::ErrorOf;

using ::testing::HasSubstr;

// The real system calls on this machine: a file that is not a V4L2 device, and a missing one.
TEST(LinuxV4l2SyscallsTest, RejectsWhatIsNotACamera) {
  for (bool libv4l2 : {false, true}) {
    SCOPED_TRACE(libv4l2 ? "libv4l2" : "plain");
    V4l2CameraOptions options;
    options.device = "/dev/null";
    options.use_libv4l2 = libv4l2;
    V4l2Camera not_a_camera(options, MakeLinuxV4l2Syscalls(libv4l2), MakeSteadyClock());
    EXPECT_THAT(ErrorOf([&] { not_a_camera.Open(); }), HasSubstr("/dev/null: not a V4L2 device"));
    options.device = "/nonexistent/video0";
    V4l2Camera missing(options, MakeLinuxV4l2Syscalls(libv4l2), MakeSteadyClock());
    EXPECT_THAT(ErrorOf([&] { missing.Open(); }), HasSubstr("cannot open: No such file or directory"));
    EXPECT_FALSE(missing.Health().connected);
  }
}

}  // namespace v4l2_linux_syscalls_test
}  // namespace robotd::drivers
