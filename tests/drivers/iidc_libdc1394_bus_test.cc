#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>

#include "drivers/iidc/iidc_bus.h"
#include "drivers/iidc/iidc_camera.h"
#include "support/error_of.h"

namespace robotd::drivers {
namespace iidc_libdc1394_bus_test {
using ::robotd::test_support::ErrorOf;

using ::testing::HasSubstr;

// The real libdc1394 seam on this machine: with no FireWire camera (the usual case here) the
// driver must fail cleanly with a message naming the cause.
TEST(Libdc1394BusTest, WithoutACameraOpenFailsCleanly) {
  std::vector<IidcCameraId> ids;
  try {
    ids = MakeLibdc1394Bus()->Enumerate();
  } catch (const DriverError& e) {
    EXPECT_THAT(e.what(), HasSubstr("iidc"));
    GTEST_SKIP() << "libdc1394 cannot start here: " << e.what();
  }
  if (!ids.empty()) GTEST_SKIP() << "a real IIDC camera is connected; not touching it from unit tests";
  IidcCamera camera(IidcCameraOptions{}, MakeLibdc1394Bus, MakeSteadyClock());
  EXPECT_THAT(ErrorOf([&] { camera.Open(); }), HasSubstr("no IIDC camera"));
  EXPECT_FALSE(camera.Health().connected);
  EXPECT_FALSE(camera.Grab(Seconds(0.01)));  // retrying later, not throwing again
}

}  // namespace iidc_libdc1394_bus_test
}  // namespace robotd::drivers
