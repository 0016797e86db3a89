#include <functional>
#include <optional>
#include <stdexcept>

#include "drivers/driver_set.h"
#include "drivers/file/file_camera.h"
#include "drivers/iidc/iidc_camera.h"
#include "drivers/odometry_heading.h"
#include "drivers/p2os/p2os_base.h"
#include "drivers/pattern/pattern_camera.h"
#include "drivers/ptu46/ptu46_pan_tilt.h"
#include "drivers/sim/sim_base.h"
#include "drivers/sim/sim_camera.h"
#include "drivers/sim/sim_config.h"
#include "drivers/sim/sim_heading.h"
#include "drivers/sim/sim_pan_tilt.h"
#include "drivers/v4l2/v4l2_camera.h"

namespace robotd::drivers {

namespace driver_factory {

// What MakeDrivers builds a device with, once every section has been read and checked.
template <typename Device>
using Build = std::function<std::unique_ptr<Device>()>;

// The drivers [camera], [ptu], [base] and [heading] select between.
struct Kinds {
  std::string camera, ptu, base, heading;
};

// One driver of a section: its config name and what reads its options. `read` checks the section
// (throwing ConfigError) and returns what builds the device; it runs before anything is built, so
// that CheckDriverConfig can validate a file without constructing the drivers (or loading a world).
template <typename Device>
struct Driver {
  const char* name;
  std::function<Build<Device>(ConfigSection, DriverSet&, const Kinds&)> read;
};

template <typename Device>
Build<Device> Nothing(ConfigSection, DriverSet&, const Kinds&) {
  return [] { return std::unique_ptr<Device>(); };
}

// A driver whose options `read` takes from its section and whose device `make` builds from them
// (once the set's clock and simulation exist).
template <typename Device, typename Options, typename Make>
std::function<Build<Device>(ConfigSection, DriverSet&, const Kinds&)> Reading(Options (*read)(ConfigSection),
                                                                              Make make) {
  return [read, make](ConfigSection section, DriverSet& set, const Kinds& kinds) -> Build<Device> {
    Options options = read(section);
    return [options, make, &set, kinds]() -> std::unique_ptr<Device> { return make(options, set, kinds); };
  };
}

// For drivers that take their options and the set's clock.
template <typename Driver>
auto WithClock = [](const auto& options, DriverSet& set, const Kinds&) {
  return std::make_unique<Driver>(options, set.clock);
};

std::unique_ptr<Camera> MakeIidc(const IidcCameraOptions& options, DriverSet& set, const Kinds&) {
  return std::make_unique<IidcCamera>(options, MakeLibdc1394Bus, set.clock);
}
std::unique_ptr<Camera> MakeV4l2(const V4l2CameraOptions& options, DriverSet& set, const Kinds&) {
  return std::make_unique<V4l2Camera>(options, MakeLinuxV4l2Syscalls(options.use_libv4l2), set.clock);
}
std::unique_ptr<Camera> MakeSimCamera(const sim::SimCameraOptions& options, DriverSet& set,
                                      const Kinds& kinds) {
  return std::make_unique<sim::SimCamera>(set.simulation, options, /*reports_ptu=*/kinds.ptu == "sim");
}
// The sim pan-tilt unit and base read their options with the world ([sim]).
Build<PanTilt> ReadSimPanTilt(ConfigSection, DriverSet& set, const Kinds&) {
  return [&set] { return std::make_unique<sim::SimPanTilt>(set.simulation); };
}
Build<Base> ReadSimBase(ConfigSection, DriverSet& set, const Kinds&) {
  return [&set] { return std::make_unique<sim::SimBase>(set.simulation); };
}
std::unique_ptr<PanTilt> MakePtu46(const Ptu46Options& options, DriverSet&, const Kinds&) {
  return std::make_unique<Ptu46PanTilt>(options);
}
std::unique_ptr<Heading> MakeSimHeading(const sim::SimHeadingOptions& options, DriverSet& set, const Kinds&) {
  return std::make_unique<sim::SimHeading>(set.simulation, options);
}
Build<Heading> ReadOdometryHeading(ConfigSection section, DriverSet& set, const Kinds& kinds) {
  if (kinds.base == "none") section.Fail("driver", "\"odometry\" needs a base: set [base] driver");
  const OdometryHeadingOptions options = ReadOdometryHeadingOptions(section);
  return [options, &set] { return std::make_unique<OdometryHeading>(set.base.get(), options, set.clock); };
}

// Each driver module adds its entry to one of these tables; the names come from them too.
const std::vector<Driver<Camera>>& CameraDrivers() {
  static const std::vector<Driver<Camera>> drivers = {
      {"pattern", Reading<Camera>(ReadPatternCameraOptions, WithClock<PatternCamera>)},
      {"iidc", Reading<Camera>(ReadIidcCameraOptions, MakeIidc)},
      {"v4l2", Reading<Camera>(ReadV4l2CameraOptions, MakeV4l2)},
      {"file", Reading<Camera>(ReadFileCameraOptions, WithClock<FileCamera>)},
      {"sim", Reading<Camera>(sim::ReadSimCameraOptions, MakeSimCamera)},
  };
  return drivers;
}

const std::vector<Driver<PanTilt>>& PanTiltDrivers() {
  static const std::vector<Driver<PanTilt>> drivers = {
      {"none", Nothing<PanTilt>},
      {"sim", ReadSimPanTilt},
      {"ptu46", Reading<PanTilt>(ReadPtu46Options, MakePtu46)},
  };
  return drivers;
}

const std::vector<Driver<Base>>& BaseDrivers() {
  static const std::vector<Driver<Base>> drivers = {
      {"none", Nothing<Base>},
      {"sim", ReadSimBase},
      {"p2os", Reading<Base>(ReadP2osOptions, WithClock<P2osBase>)},
  };
  return drivers;
}

const std::vector<Driver<Heading>>& HeadingDrivers() {
  static const std::vector<Driver<Heading>> drivers = {
      {"none", Nothing<Heading>},
      {"sim", Reading<Heading>(sim::ReadSimHeadingOptions, MakeSimHeading)},
      {"odometry", ReadOdometryHeading},
  };
  return drivers;
}

// The names of one table, in its order (one table per device type, so one list each).
template <typename Device>
const std::vector<std::string>& NamesOf(const std::vector<Driver<Device>>& drivers) {
  static const std::vector<std::string> names = [&] {
    std::vector<std::string> list;
    for (const auto& driver : drivers) list.emplace_back(driver.name);
    return list;
  }();
  return names;
}

template <typename Device>
Build<Device> Read(const std::vector<Driver<Device>>& drivers, const std::string& kind, ConfigSection section,
                   DriverSet& set, const Kinds& kinds) {
  for (const auto& driver : drivers) {
    if (kind == driver.name) return driver.read(section, set, kinds);
  }
  section.Fail("driver", "no driver named \"" + kind + "\"");  // Choice() let only known names through
}

// Reads and checks every section; builds the drivers only when `build` is set.
DriverSet ReadDrivers(ConfigSection root, bool build) {
  DriverSet set;
  set.clock = MakeSteadyClock();
  ConfigSection camera = root.Section("camera");
  ConfigSection ptu = root.Section("ptu");
  ConfigSection base = root.Section("base");
  ConfigSection heading = root.Section("heading");
  Kinds kinds;
  kinds.camera = camera.Choice("driver", "pattern", CameraDriverNames());
  kinds.ptu = ptu.Choice("driver", "none", PanTiltDriverNames());
  kinds.base = base.Choice("driver", "none", BaseDriverNames());
  kinds.heading = heading.Choice("driver", "none", HeadingDriverNames());
  // The sim drivers of one set share one world and one clock: built once, from [sim].
  std::optional<sim::SimulationConfig> simulation;
  if (kinds.camera == "sim" || kinds.ptu == "sim" || kinds.base == "sim" || kinds.heading == "sim") {
    simulation = sim::ReadSimulationConfig(root, kinds.base == "sim", kinds.ptu == "sim");
  } else {
    root.Ignore("sim");
  }
  const Build<PanTilt> make_pan_tilt = Read(PanTiltDrivers(), kinds.ptu, ptu, set, kinds);
  const Build<Camera> make_camera = Read(CameraDrivers(), kinds.camera, camera, set, kinds);
  const Build<Base> make_base = Read(BaseDrivers(), kinds.base, base, set, kinds);
  const Build<Heading> make_heading = Read(HeadingDrivers(), kinds.heading, heading, set, kinds);
  if (!build) return set;
  if (simulation) {
    set.simulation = sim::MakeSimulation(*simulation);
    set.clock = set.simulation->clock();
  }
  set.pan_tilt = make_pan_tilt();
  set.camera = make_camera();
  if (kinds.camera == "sim" || kinds.camera == "pattern" || kinds.camera == "file") {
    // Mock cameras can be told to fail like hardware does (hardware-in-the-loop tests).
    set.camera_faults = std::make_shared<CameraFaultSwitch>();
    set.camera = std::make_unique<FaultInjectingCamera>(std::move(set.camera), set.camera_faults, set.clock);
  }
  set.base = make_base();
  set.heading = make_heading();  // after the base: odometry reads it
  return set;
}

}  // namespace driver_factory

namespace df = driver_factory;
const std::vector<std::string>& CameraDriverNames() { return df::NamesOf(df::CameraDrivers()); }
const std::vector<std::string>& PanTiltDriverNames() { return df::NamesOf(df::PanTiltDrivers()); }
const std::vector<std::string>& BaseDriverNames() { return df::NamesOf(df::BaseDrivers()); }
const std::vector<std::string>& HeadingDriverNames() { return df::NamesOf(df::HeadingDrivers()); }

DriverSet MakeDrivers(ConfigSection root) { return driver_factory::ReadDrivers(root, /*build=*/true); }

void CheckDriverConfig(ConfigSection root) { driver_factory::ReadDrivers(root, /*build=*/false); }

}  // namespace robotd::drivers
