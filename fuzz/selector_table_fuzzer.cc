// The method selector's table (perception/method_selection/method_selector.h Read): byte 0 is
// ignored (one version), the rest is the payload. Any payload loads (and selects for a frame) or
// is refused with a FileError naming the file.
#include "core/atomic_file.h"
#include "fuzz/fuzz_support.h"
#include "perception/method_selection/method_selector.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  robotd::fuzz::QuietLogs();
  const auto input = robotd::fuzz::SplitContainerInput(data, size, {1});
  const auto path = robotd::fuzz::ScratchFile("selector.bin",
                                              robotd::fuzz::Container("RBDSELQT", input.version, input.payload));
  try {
    const auto selector = robotd::perception::MethodSelector::Read(path);
    robotd::perception::ImageAttributes attributes;
    attributes.full = {120, 40, 6.5};
    attributes.reduced = attributes.full;
    attributes.dog_count = 300;
    (void)selector.Select(attributes);
  } catch (const robotd::FileError&) {
  }
  return 0;
}
