#include "tools/evaluate_localization/image_folders.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "core/options_check.h"
#include "navigation/localization.h"
#include "perception/features/detect_features.h"
#include "tools/evaluate_localization/localization_report.h"
#include "tools/evaluate_localization/sim_panoramas.h"

namespace robotd::tools::evaluate_localization {

namespace {

std::vector<std::filesystem::path> Images(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".ppm" || ext == ".pgm" || ext == ".bmp")
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string Trim(std::string s) {
  const auto first = s.find_first_not_of(" \t\r\"");
  const auto last = s.find_last_not_of(" \t\r\"");
  return first == std::string::npos ? std::string() : s.substr(first, last - first + 1);
}

}  // namespace

void ImageFolderOptions::Check() const {
  const std::string detectors_problem = perception::DetectorCombinationProblem(detectors);
  OptionsCheck("ImageFolderOptions")
      .That(horizontal_fov_deg > 0 && horizontal_fov_deg <= 360, "horizontal_fov_deg",
            "must be in (0, 360], got " + FormatOptionNumber(horizontal_fov_deg))
      .That(detectors_problem.empty(), "detectors", detectors_problem)
      .AtLeast("top_k", top_k, 1);
}

int EvaluateImageFolders(const ImageFolderOptions& options) {
  options.Check();
  const double fov_rad = options.horizontal_fov_deg * M_PI / 180;
  std::vector<navigation::MapPlace> nodes;
  for (const auto& file : Images(options.map_dir)) {
    const cv::Mat image = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    if (image.empty()) {
      std::cerr << "evaluate_localization: cannot read " << file << "\n";
      return 1;
    }
    nodes.push_back({file.filename().string(), SignatureOfImage(image, fov_rad, options.detectors)});
  }
  // Ground truth: query file, acceptable map file(s) (further columns or ';'-separated).
  std::map<std::string, std::set<std::string>> truth;
  std::ifstream csv(options.truth_csv);
  if (!csv) {
    std::cerr << "evaluate_localization: cannot read " << options.truth_csv << "\n";
    return 1;
  }
  std::string line;
  while (std::getline(csv, line)) {
    if (Trim(line).empty() || Trim(line)[0] == '#') continue;
    std::replace(line.begin(), line.end(), ';', ',');
    std::stringstream cells(line);
    std::string cell, query;
    std::getline(cells, query, ',');
    query = Trim(query);
    if (query == "query") continue;  // header
    while (std::getline(cells, cell, ',')) {
      if (!Trim(cell).empty()) truth[query].insert(Trim(cell));
    }
  }
  navigation::LocalizerOptions localizer_options;
  localizer_options.detectors = options.detectors;
  localizer_options.mode = navigation::VerificationMode::kExhaustive;  // recall@5 needs every node's inliers
  navigation::Localizer localizer(nodes, nullptr, localizer_options);
  localizer.RebuildVocabulary();
  localizer_options.mode = navigation::VerificationMode::kTopK;
  localizer_options.top_k = options.top_k;
  const navigation::Localizer reranked(nodes, localizer.vocabulary(), localizer_options);

  std::vector<QueryOutcome> outcomes, reranked_outcomes;
  int vt_top1 = 0, vt_top5 = 0;
  std::printf("| query | answer | inliers | runner-up | confidence | right |\n|---|---|---|---|---|---|\n");
  for (const auto& file : Images(options.query_dir)) {
    const std::string name = file.filename().string();
    const auto it = truth.find(name);
    if (it == truth.end()) continue;
    const cv::Mat image = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    if (image.empty()) continue;
    const navigation::PlaceSignature query = SignatureOfImage(image, fov_rad, options.detectors);
    const navigation::LocalizationResult result = localizer.Localize(query);
    std::vector<navigation::NodeEvidence> by_inliers = result.verified;
    std::stable_sort(by_inliers.begin(), by_inliers.end(),
                     [](const auto& a, const auto& b) { return a.inliers > b.inliers; });
    QueryOutcome outcome;
    outcome.correct = result.localized && it->second.count(result.node_name) > 0;
    outcome.confidence = result.confidence;
    for (size_t i = 0; i < by_inliers.size() && i < 5; ++i) {
      if (by_inliers[i].inliers > 0 && it->second.count(nodes[static_cast<size_t>(by_inliers[i].node)].name))
        outcome.in_top5_by_inliers = true;
    }
    outcomes.push_back(outcome);
    const navigation::LocalizationResult fast = reranked.Localize(query);
    QueryOutcome fast_outcome = outcome;
    fast_outcome.correct = fast.localized && it->second.count(fast.node_name) > 0;
    fast_outcome.confidence = fast.confidence;
    reranked_outcomes.push_back(fast_outcome);
    for (size_t i = 0; i < fast.ranking.size() && i < 5; ++i) {
      if (it->second.count(nodes[static_cast<size_t>(fast.ranking[i])].name)) {
        vt_top1 += i == 0;
        ++vt_top5;
        break;
      }
    }
    std::printf("| %s | %s | %d | %s (%d) | %.2f | %s |\n", name.c_str(), result.node_name.c_str(),
                result.inliers, result.runner_up_name.c_str(), result.runner_up_inliers, result.confidence,
                outcome.correct ? "yes" : "no");
  }
  if (outcomes.empty()) {
    std::cerr << "evaluate_localization: no query image has a ground-truth row\n";
    return 1;
  }
  const double n = static_cast<double>(outcomes.size());
  int top1 = 0, top5 = 0, fast_top1 = 0;
  for (const auto& o : outcomes) top1 += o.correct, top5 += o.in_top5_by_inliers;
  for (const auto& o : reranked_outcomes) fast_top1 += o.correct;
  const PrecisionRecall pr = ConfidencePrecisionRecall(outcomes);
  std::printf("\n%zu map images, %zu queries, %s, single-image mode (%.0f-degree views)\n\n", nodes.size(),
              outcomes.size(), options.detectors.c_str(), options.horizontal_fov_deg);
  std::printf("| measure | exhaustive | VT top-%d |\n|---|---|---|\n", options.top_k);
  std::printf("| top-1 | %s | %s |\n", Percent(top1 / n).c_str(), Percent(fast_top1 / n).c_str());
  std::printf("| recall@5 (by inliers) | %s | |\n", Percent(top5 / n).c_str());
  std::printf("| VT re-ranking top-1 / top-5 | | %s / %s |\n", Percent(vt_top1 / n).c_str(),
              Percent(vt_top5 / n).c_str());
  std::printf("| recall at 100%% precision (confidence >= %.3f) | %s | %s |\n",
              pr.threshold_at_full_precision, Percent(pr.recall_at_full_precision).c_str(),
              Percent(ConfidencePrecisionRecall(reranked_outcomes).recall_at_full_precision).c_str());
  std::printf("| average precision | %.3f | |\n", pr.average_precision);
  return 0;
}

}  // namespace robotd::tools::evaluate_localization
