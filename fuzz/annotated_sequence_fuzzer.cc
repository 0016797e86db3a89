// Annotated sequences (perception/evaluation/annotated_sequence.h, JSON): any text is a sequence
// or a SequenceFormatError naming the file and the field; nothing else escapes.
#include <string_view>

#include "core/atomic_file.h"
#include "fuzz/fuzz_support.h"
#include "perception/evaluation/annotated_sequence.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  robotd::fuzz::QuietLogs();
  const auto path =
      robotd::fuzz::ScratchFile("sequence.json", std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    (void)robotd::perception::ReadAnnotatedSequence(path);
  } catch (const robotd::perception::SequenceFormatError&) {
  } catch (const robotd::FileError&) {
  }
  return 0;
}
