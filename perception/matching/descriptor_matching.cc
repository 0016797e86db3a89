#include "perception/matching/descriptor_matching.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/options_check.h"

namespace robotd::perception {

namespace {

void ValidatePair(const cv::Mat& query, const cv::Mat& train) {
  for (const cv::Mat* m : {&query, &train}) {
    if (m->empty() && m->cols == 0) continue;
    if (m->type() != CV_32FC1) {
      throw InvalidDescriptorsError("MatchDescriptors: descriptors must be CV_32FC1, got " +
                                    cv::typeToString(m->type()));
    }
  }
  if (query.rows > 0 && train.rows > 0 && query.cols != train.cols) {
    throw InvalidDescriptorsError("MatchDescriptors: query descriptors have " + std::to_string(query.cols) +
                                  " columns but train descriptors have " + std::to_string(train.cols));
  }
}

}  // namespace

void MatchOptions::Check() const {
  OptionsCheck("MatchOptions")
      .That(max_distance_ratio > 0 && max_distance_ratio <= 1, "max_distance_ratio",
            "must be in (0, 1], got " + FormatOptionNumber(max_distance_ratio));
  search.Check();
}

std::vector<FeatureMatch> MatchDescriptors(const cv::Mat& query, const NearestNeighborIndex& train_index,
                                           const cv::Mat& train, const MatchOptions& options) {
  ValidatePair(query, train);
  options.Check();
  if (train_index.size() != train.rows) {
    throw std::invalid_argument("MatchDescriptors: the index holds " + std::to_string(train_index.size()) +
                                " rows but train has " + std::to_string(train.rows));
  }
  std::vector<FeatureMatch> matches;
  if (query.rows == 0 || train.rows == 0) return matches;

  const Neighbors forward = train_index.Search(query, 2);
  for (int q = 0; q < query.rows; ++q) {
    const int t = forward.indices.at<int>(q, 0);
    if (t < 0) continue;
    const float first = forward.distances.at<float>(q, 0);
    const float second = forward.distances.at<float>(q, 1);
    // Lowe's test: a distinctive match is much closer than the runner-up. With a single train
    // row there is no runner-up and the test cannot reject.
    const float ratio = std::isfinite(second) ? (second > 0 ? first / second : 1.0f) : 0.0f;
    if (std::isfinite(second) && !(ratio < options.max_distance_ratio || options.max_distance_ratio >= 1)) {
      continue;
    }
    matches.push_back({q, t, first, ratio});
  }
  if (!options.mutual || matches.empty()) return matches;

  // Reciprocal check (thesis 3.2): the nearest query of each matched train row must be the query
  // that chose it. Only the matched train rows are searched, exactly.
  cv::Mat matched_train(static_cast<int>(matches.size()), train.cols, CV_32F);
  for (size_t i = 0; i < matches.size(); ++i)
    train.row(matches[i].train).copyTo(matched_train.row(static_cast<int>(i)));
  const auto query_index = BuildNearestNeighborIndex(query, {NeighborSearchKind::kExact});
  const Neighbors backward = query_index->Search(matched_train, 1);
  std::vector<FeatureMatch> mutual;
  mutual.reserve(matches.size());
  for (size_t i = 0; i < matches.size(); ++i) {
    const int nearest_query = backward.indices.at<int>(static_cast<int>(i), 0);
    const float nearest_distance = backward.distances.at<float>(static_cast<int>(i), 0);
    // Ties (two identical query descriptors) count as reciprocal.
    if (nearest_query == matches[i].query || nearest_distance >= matches[i].distance)
      mutual.push_back(matches[i]);
  }
  return mutual;
}

std::vector<FeatureMatch> MatchDescriptors(const cv::Mat& query, const cv::Mat& train,
                                           const MatchOptions& options) {
  options.Check();
  ValidatePair(query, train);
  if (query.rows == 0 || train.rows == 0) return {};
  const auto index = BuildNearestNeighborIndex(train, options.search);
  return MatchDescriptors(query, *index, train, options);
}

}  // namespace robotd::perception
