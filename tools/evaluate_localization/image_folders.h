#pragma once
// The real-image mode: a folder of map images (one node each), a folder of query images and a CSV
// of ground truth (query file, then the acceptable map files), each image one view in
// single-image mode (thesis 3.4.2). Prints top-1, recall@5 and recall at 100% precision.
#include <filesystem>
#include <string>

namespace robotd::tools::evaluate_localization {

struct ImageFolderOptions {
  std::filesystem::path map_dir, query_dir, truth_csv;
  double horizontal_fov_deg = 45;  // of the camera that took the images
  std::string detectors = "M+HA+HE";
  int top_k = 5;

  void Check() const;  // throws std::invalid_argument naming the field
};

// Returns the process exit code (0 done, 1 failure).
int EvaluateImageFolders(const ImageFolderOptions& options);

}  // namespace robotd::tools::evaluate_localization
