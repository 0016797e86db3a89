// The SIFT object database file (perception/sift_recognition/object_database.h Load, versions
// 1-3): byte 0 picks the version, the rest is the payload. Any payload loads or is refused with
// a FileError naming the file; counts are checked against the bytes left before allocating.
#include "core/atomic_file.h"
#include "fuzz/fuzz_support.h"
#include "perception/sift_recognition/object_database.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  robotd::fuzz::QuietLogs();
  const auto input = robotd::fuzz::SplitContainerInput(data, size, {1, 2, 3});
  const auto path = robotd::fuzz::ScratchFile("objects.bin",
                                              robotd::fuzz::Container("RDSIFTDB", input.version, input.payload));
  try {
    const auto database = robotd::perception::SiftObjectDatabase::Load(path);
    (void)database.objects().size();
  } catch (const robotd::FileError&) {
  }
  return 0;
}
