#include <stdexcept>

#include "drivers/driver_set.h"
#include "drivers/pattern/pattern_camera.h"
#include "drivers/file/file_camera.h"
#include "drivers/iidc/iidc_camera.h"
#include "drivers/v4l2/v4l2_camera.h"

namespace robotd::drivers {

// Each driver module adds its names to these lists and a branch to the Make* function below.
const std::vector<std::string>& CameraDriverNames() {
  static const std::vector<std::string> names = {"pattern", "iidc", "v4l2", "file"};
  return names;
}
const std::vector<std::string>& PanTiltDriverNames() {
  static const std::vector<std::string> names = {"none"};
  return names;
}
const std::vector<std::string>& BaseDriverNames() {
  static const std::vector<std::string> names = {"none"};
  return names;
}
const std::vector<std::string>& HeadingDriverNames() {
  static const std::vector<std::string> names = {"none"};
  return names;
}

namespace {

std::unique_ptr<Camera> MakeCamera(const std::string& kind, ConfigSection section, const DriverSet& set) {
  if (kind == "pattern") return std::make_unique<PatternCamera>(ReadPatternCameraOptions(section), set.clock);
  if (kind == "iidc") return std::make_unique<IidcCamera>(ReadIidcCameraOptions(section), MakeLibdc1394Bus, set.clock);
  if (kind == "v4l2") {
    V4l2CameraOptions options = ReadV4l2CameraOptions(section);
    auto syscalls = MakeLinuxV4l2Syscalls(options.use_libv4l2);
    return std::make_unique<V4l2Camera>(std::move(options), std::move(syscalls), set.clock);
  }
  if (kind == "file") return std::make_unique<FileCamera>(ReadFileCameraOptions(section), set.clock);
  section.Fail("driver", "no camera driver named \"" + kind + "\"");
}

std::unique_ptr<PanTilt> MakePanTilt(const std::string& kind, ConfigSection section, const DriverSet&) {
  if (kind == "none") return nullptr;
  section.Fail("driver", "no pan-tilt driver named \"" + kind + "\"");
}

std::unique_ptr<Base> MakeBase(const std::string& kind, ConfigSection section, const DriverSet&) {
  if (kind == "none") return nullptr;
  section.Fail("driver", "no base driver named \"" + kind + "\"");
}

std::unique_ptr<Heading> MakeHeading(const std::string& kind, ConfigSection section, const DriverSet&) {
  if (kind == "none") return nullptr;
  section.Fail("driver", "no heading driver named \"" + kind + "\"");
}

}  // namespace

DriverSet MakeDrivers(ConfigSection root) {
  DriverSet set;
  set.clock = MakeSteadyClock();
  ConfigSection camera = root.Section("camera");
  set.camera = MakeCamera(camera.Choice("driver", "pattern", CameraDriverNames()), camera, set);
  ConfigSection ptu = root.Section("ptu");
  set.pan_tilt = MakePanTilt(ptu.Choice("driver", "none", PanTiltDriverNames()), ptu, set);
  ConfigSection base = root.Section("base");
  set.base = MakeBase(base.Choice("driver", "none", BaseDriverNames()), base, set);
  ConfigSection heading = root.Section("heading");
  set.heading = MakeHeading(heading.Choice("driver", "none", HeadingDriverNames()), heading, set);
  return set;
}

}  // namespace robotd::drivers
