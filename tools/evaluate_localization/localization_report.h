#pragma once
// Tables of the localization evaluation: % correct against distance, mean and standard deviation
// over sequences, precision-recall of the confidence.
#include <string>
#include <vector>

#include "core/statistics.h"

namespace robotd::tools::evaluate_localization {

struct QueryOutcome {
  int sequence = 0;
  double distance_m = 0;
  bool correct = false;
  double confidence = 0;
  double yaw_error_rad = -1;  // negative when not applicable
  int truth_rank = -1;        // position of the right node in the vocabulary-tree ranking
  bool in_top5_by_inliers = false;
};

struct MeanStd {
  double mean = 0, std = 0;
};
// Per-sequence share of correct outcomes, then mean and (population) std over sequences.
MeanStd CorrectOverSequences(const std::vector<QueryOutcome>& outcomes, int sequences);

struct PrecisionRecall {
  double recall_at_full_precision = 0;  // largest recall with every answer above the threshold right
  double threshold_at_full_precision = 0;
  double average_precision = 0;
  std::vector<std::pair<double, double>> curve;  // (recall, precision) at each distinct confidence
};
PrecisionRecall ConfidencePrecisionRecall(const std::vector<QueryOutcome>& outcomes);

using robotd::Median;
using robotd::Percentile;
std::string Percent(double fraction);

}  // namespace robotd::tools::evaluate_localization
