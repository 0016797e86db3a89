// The vocabulary tree file (perception/vocabulary_tree/vocabulary_tree.h Read, versions 1-3):
// byte 0 picks the version, the rest is the payload. Any payload loads or is refused with a
// FileError naming the file; a tree that loads can quantize a descriptor.
#include <vector>

#include "core/atomic_file.h"
#include "fuzz/fuzz_support.h"
#include "perception/vocabulary_tree/vocabulary_tree.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  robotd::fuzz::QuietLogs();
  const auto input = robotd::fuzz::SplitContainerInput(data, size, {1, 2, 3});
  const auto path = robotd::fuzz::ScratchFile("tree.bin",
                                              robotd::fuzz::Container("RBDVTREE", input.version, input.payload));
  try {
    const auto tree = robotd::perception::VocabularyTree::Read(path);
    const cv::Mat descriptor(1, 128, CV_32F, cv::Scalar(0.05));
    (void)tree.QuantizeToLeaves(descriptor);
  } catch (const robotd::FileError&) {
  }
  return 0;
}
