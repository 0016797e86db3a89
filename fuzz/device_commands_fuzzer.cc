// The JSON arguments of the device commands (daemon/device_commands.h: ptu.*, base.*) on the
// simulated pan-tilt unit and base, through the daemon's own request parsing and argument
// checks: every line gets one reply line of valid JSON; out-of-range, huge or odd values are
// refused with invalid_args, never passed to the devices or thrown as anything else.
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>
#include <variant>

#include "core/config_reader.h"
#include "daemon/command_registry.h"
#include "daemon/device_commands.h"
#include "daemon/device_ownership.h"
#include "daemon/protocol.h"
#include "drivers/driver_set.h"
#include "fuzz/fuzz_support.h"

namespace {

using robotd::protocol::Json;

struct Setup {
  Setup() {
    robotd::fuzz::QuietLogs();
    doc = std::make_unique<robotd::ConfigDocument>(robotd::ConfigDocument::Parse(
        "[camera]\ndriver = \"pattern\"\n[ptu]\ndriver = \"sim\"\n[base]\ndriver = \"sim\"\n[sim]\nworld = \"" +
            std::string(ROBOTD_FUZZ_SOURCE_DIR) + "/config/worlds/square_room.toml\"\ntime_scale = 20.0\n",
        "fuzz.toml"));
    drivers = robotd::drivers::MakeDrivers(doc->Root());
    drivers.pan_tilt->Open();
    drivers.base->Open();
    commands = std::make_unique<robotd::DeviceCommands>(drivers, ownership);
    commands->Register(registry);
  }
  std::unique_ptr<robotd::ConfigDocument> doc;
  robotd::drivers::DriverSet drivers;
  robotd::DeviceOwnership ownership;
  robotd::CommandRegistry registry;
  std::unique_ptr<robotd::DeviceCommands> commands;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Setup* setup = new Setup();  // lives to the end: the drivers' threads keep running
  const auto parsed = robotd::protocol::ParseRequest(std::string_view(reinterpret_cast<const char*>(data), size));
  const auto* request = std::get_if<robotd::protocol::Request>(&parsed);
  if (request == nullptr) return 0;
  const std::string reply = setup->registry.Dispatch(robotd::CommandContext{1}, *request);
  if (reply.empty() || reply.back() != '\n' || reply.find('\n') != reply.size() - 1) std::abort();
  const Json message = Json::parse(reply, nullptr, false);
  if (message.is_discarded() || !message.contains("ok")) std::abort();
  // A handler's failure other than a refusal is an "internal" error: a bug to find.
  if (!message["ok"].get<bool>() && message["error"]["code"] == robotd::protocol::kInternal) std::abort();
  setup->commands->Tick();
  return 0;
}
