// The vocabulary-tree database file (perception/vocabulary_tree/vocabulary_database.h Read) for
// the small tree of fuzz/data/tree.bin (made by fuzz/make_corpus): byte 0 is ignored (one
// version), the rest is the payload. Any payload loads (and answers a query) or is refused with
// a FileError naming the file.
#include <memory>

#include "core/atomic_file.h"
#include "fuzz/fuzz_support.h"
#include "perception/vocabulary_tree/vocabulary_database.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  robotd::fuzz::QuietLogs();
  static const auto tree = std::make_shared<const robotd::perception::VocabularyTree>(
      robotd::perception::VocabularyTree::Read(ROBOTD_FUZZ_DATA_DIR "/tree.bin"));
  const auto input = robotd::fuzz::SplitContainerInput(data, size, {1});
  const auto path = robotd::fuzz::ScratchFile("database.bin",
                                              robotd::fuzz::Container("RBDVTDBS", input.version, input.payload));
  try {
    const auto database = robotd::perception::VocabularyDatabase::Read(path, tree);
    const cv::Mat descriptors(3, 128, CV_32F, cv::Scalar(0.05));
    (void)database.Query(descriptors, 5);
  } catch (const robotd::FileError&) {
  }
  return 0;
}
