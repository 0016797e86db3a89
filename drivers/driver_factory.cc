#include <stdexcept>

#include "drivers/driver_set.h"
#include "drivers/pattern/pattern_camera.h"
#include "drivers/ptu46/ptu46_pan_tilt.h"
#include "drivers/p2os/p2os_base.h"
#include "drivers/odometry_heading.h"
#include "drivers/file/file_camera.h"
#include "drivers/iidc/iidc_camera.h"
#include "drivers/v4l2/v4l2_camera.h"
#include "drivers/sim/sim_base.h"
#include "drivers/sim/sim_camera.h"
#include "drivers/sim/sim_config.h"
#include "drivers/sim/sim_heading.h"
#include "drivers/sim/sim_pan_tilt.h"

namespace robotd::drivers {

// Each driver module adds its names to these lists and a branch to the Make* function below.
const std::vector<std::string>& CameraDriverNames() {
  static const std::vector<std::string> names = {"pattern", "iidc", "v4l2", "file", "sim"};
  return names;
}
const std::vector<std::string>& PanTiltDriverNames() {
  static const std::vector<std::string> names = {"none", "sim", "ptu46"};
  return names;
}
const std::vector<std::string>& BaseDriverNames() {
  static const std::vector<std::string> names = {"none", "sim", "p2os"};
  return names;
}
const std::vector<std::string>& HeadingDriverNames() {
  static const std::vector<std::string> names = {"none", "sim", "odometry"};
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
  if (kind == "sim") {
    return std::make_unique<sim::SimCamera>(set.simulation, sim::ReadSimCameraOptions(section), set.pan_tilt != nullptr &&
                                                                                                  set.pan_tilt->Kind() == "sim");
  }
  section.Fail("driver", "no camera driver named \"" + kind + "\"");
}

std::unique_ptr<PanTilt> MakePanTilt(const std::string& kind, ConfigSection section, const DriverSet& set) {
  if (kind == "none") return nullptr;
  if (kind == "sim") return std::make_unique<sim::SimPanTilt>(set.simulation);  // options read with the world
  if (kind == "ptu46") return std::make_unique<Ptu46PanTilt>(ReadPtu46Options(section));
  section.Fail("driver", "no pan-tilt driver named \"" + kind + "\"");
}

std::unique_ptr<Base> MakeBase(const std::string& kind, ConfigSection section, const DriverSet& set) {
  if (kind == "none") return nullptr;
  if (kind == "sim") return std::make_unique<sim::SimBase>(set.simulation);  // options read with the world
  if (kind == "p2os") return std::make_unique<P2osBase>(ReadP2osOptions(section), set.clock);
  section.Fail("driver", "no base driver named \"" + kind + "\"");
}

std::unique_ptr<Heading> MakeHeading(const std::string& kind, ConfigSection section, const DriverSet& set) {
  if (kind == "none") return nullptr;
  if (kind == "sim") return std::make_unique<sim::SimHeading>(set.simulation, sim::ReadSimHeadingOptions(section));
  if (kind == "odometry") {
    if (set.base == nullptr) section.Fail("driver", "\"odometry\" needs a base: set [base] driver");
    return std::make_unique<OdometryHeading>(set.base.get(), ReadOdometryHeadingOptions(section), set.clock);
  }
  section.Fail("driver", "no heading driver named \"" + kind + "\"");
}

}  // namespace

DriverSet MakeDrivers(ConfigSection root) {
  DriverSet set;
  set.clock = MakeSteadyClock();
  ConfigSection camera = root.Section("camera");
  ConfigSection ptu = root.Section("ptu");
  ConfigSection base = root.Section("base");
  ConfigSection heading = root.Section("heading");
  const std::string camera_kind = camera.Choice("driver", "pattern", CameraDriverNames());
  const std::string ptu_kind = ptu.Choice("driver", "none", PanTiltDriverNames());
  const std::string base_kind = base.Choice("driver", "none", BaseDriverNames());
  const std::string heading_kind = heading.Choice("driver", "none", HeadingDriverNames());
  // The sim drivers of one set share one world and one clock: built once, from [sim].
  if (camera_kind == "sim" || ptu_kind == "sim" || base_kind == "sim" || heading_kind == "sim") {
    set.simulation = sim::MakeSimulation(root, base_kind == "sim", ptu_kind == "sim");
    set.clock = set.simulation->clock();
  } else {
    root.Ignore("sim");
  }
  set.pan_tilt = MakePanTilt(ptu_kind, ptu, set);
  set.camera = MakeCamera(camera_kind, camera, set);
  set.base = MakeBase(base_kind, base, set);
  set.heading = MakeHeading(heading_kind, heading, set);
  return set;
}

}  // namespace robotd::drivers
