#include "tools/evaluate_localization/localization_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace robotd::tools::evaluate_localization {

MeanStd CorrectOverSequences(const std::vector<QueryOutcome>& outcomes, int sequences) {
  std::vector<double> rates;
  for (int s = 0; s < sequences; ++s) {
    int total = 0, correct = 0;
    for (const auto& o : outcomes) {
      if (o.sequence != s) continue;
      ++total;
      correct += o.correct;
    }
    if (total > 0) rates.push_back(static_cast<double>(correct) / total);
  }
  MeanStd result;
  if (rates.empty()) return result;
  for (double r : rates) result.mean += r;
  result.mean /= static_cast<double>(rates.size());
  for (double r : rates) result.std += (r - result.mean) * (r - result.mean);
  result.std = std::sqrt(result.std / static_cast<double>(rates.size()));
  return result;
}

PrecisionRecall ConfidencePrecisionRecall(const std::vector<QueryOutcome>& outcomes) {
  std::vector<QueryOutcome> sorted = outcomes;
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& a, const auto& b) { return a.confidence > b.confidence; });
  PrecisionRecall pr;
  const double total = static_cast<double>(sorted.size());
  if (sorted.empty()) return pr;
  // Recall here is the share of all queries answered (and right) above the threshold: an answer
  // below the threshold counts as "not localized".
  int correct = 0;
  bool perfect = true;
  double previous_recall = 0;
  for (size_t i = 0; i < sorted.size(); ++i) {
    correct += sorted[i].correct;
    if (!sorted[i].correct) perfect = false;
    const bool last_of_value = i + 1 == sorted.size() || sorted[i + 1].confidence != sorted[i].confidence;
    if (!last_of_value) continue;
    const double recall = correct / total;
    const double precision = correct / static_cast<double>(i + 1);
    pr.curve.emplace_back(recall, precision);
    pr.average_precision += (recall - previous_recall) * precision;
    previous_recall = recall;
    if (perfect) {
      pr.recall_at_full_precision = recall;
      pr.threshold_at_full_precision = sorted[i].confidence;
    }
  }
  return pr;
}

std::string Percent(double fraction) {
  char text[32];
  std::snprintf(text, sizeof text, "%.0f%%", 100 * fraction);
  return text;
}

}  // namespace robotd::tools::evaluate_localization
