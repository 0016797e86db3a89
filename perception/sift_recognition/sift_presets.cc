#include "perception/sift_recognition/sift_presets.h"

#include <sstream>
#include <stdexcept>

namespace robotd::perception {
namespace {

struct TableRow {
  const char* name;
  float distance_ratio;
  const char* detectors;
  bool surf_substituted;
  int min_matches;
  bool ransac;
  bool heuristics;
};

// Thesis Table 5.2. Every row: HT with NMS, approximate NN, IRLS.
constexpr TableRow kTable52[] = {
    {"config1", 0.8f, "D", true, 5, false, false},   {"config2", 0.8f, "D", true, 3, true, true},
    {"config3", 0.8f, "D", false, 10, false, false}, {"config4", 0.8f, "D", false, 10, true, true},
    {"config5", 0.8f, "D", false, 5, true, true},    {"config6", 0.8f, "HEL", false, 10, true, true},
};

// Issue 18, bench_sift_real_pairs: the combination with the best recall on real and synthetic
// viewpoint changes for its cost per frame (docs/sift_recognition.md "Real photographs").
constexpr const char* kViewpointDetectors = "D+HE";

}  // namespace

SiftRecognizerOptions SiftRecognitionPreset(std::string_view name) {
  if (name == "default") return SiftRecognizerOptions{};
  if (name == "viewpoint") {
    SiftRecognizerOptions options;
    options.detectors = kViewpointDetectors;
    return options;
  }
  for (const TableRow& row : kTable52) {
    if (name != row.name) continue;
    SiftRecognizerOptions options;
    options.detectors = row.detectors;
    options.distance_ratio = row.distance_ratio;
    options.min_matches = row.min_matches;
    options.hough.non_maxima_suppression = true;
    options.search.kind = NeighborSearchKind::kKdForest;
    options.use_ransac = row.ransac;
    options.use_heuristics = row.heuristics;
    return options;
  }
  std::string known;
  for (const std::string& n : SiftRecognitionPresetNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown SIFT recognition preset \"" + std::string(name) +
                              "\" (known: " + known + ")");
}

std::vector<std::string> SiftRecognitionPresetNames() {
  std::vector<std::string> names{"default", "viewpoint"};
  for (const TableRow& row : kTable52) names.emplace_back(row.name);
  return names;
}

std::string DescribeSiftPreset(std::string_view name) {
  const SiftRecognizerOptions options = SiftRecognitionPreset(name);
  std::ostringstream text;
  text << name << ": " << options.detectors;
  for (const TableRow& row : kTable52)
    if (name == row.name && row.surf_substituted) text << " (for SURF)";
  text << ", ratio ";
  if (options.distance_ratio > 0)
    text << options.distance_ratio;
  else
    text << "per detector";
  text << ", min " << options.min_matches << ", " << (options.hough.non_maxima_suppression ? "NMS" : "no NMS")
       << ", " << (options.use_ransac ? "RANSAC+IRLS" : "IRLS")
       << (options.use_heuristics ? ", heuristics" : "");
  return text.str();
}

}  // namespace robotd::perception
