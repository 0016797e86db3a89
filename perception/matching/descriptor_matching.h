#pragma once
// Nearest-neighbour descriptor matching with Lowe's distance-ratio test and reciprocal (mutual)
// matching, as used to compare panoramas (thesis 3.2) and for SIFT object recognition (ch. 5).
#include <opencv2/core.hpp>
#include <vector>

#include "perception/matching/nearest_neighbors.h"

namespace robotd::perception {

struct FeatureMatch {
  int query = -1;      // row in the query descriptors
  int train = -1;      // row in the train (database) descriptors
  float distance = 0;  // Euclidean descriptor distance to the nearest neighbour
  float ratio = 0;     // distance / second-neighbour distance (0..1; 0 when there is no second)
};

struct MatchOptions {
  // Accept a match when nearest / second-nearest distance < this. Lowe 2004: 0.8; thesis ch. 5:
  // 0.7 is best for DoG, 0.6 for Harris/Hessian detectors. 1 disables the test.
  float max_distance_ratio = 0.8f;
  // Reciprocal matching (thesis 3.2): keep q->t only if q is also the nearest query of t.
  bool mutual = true;
  // Search used from query to train. The reverse search for the mutual check is always exact
  // (it only runs for the accepted train rows).
  NeighborSearchOptions search;

  void Check() const;  // throws std::invalid_argument naming the field
};

// Matches every query row against the train rows (both CV_32F with equal column counts).
// Returns matches sorted by query index. Throws InvalidDescriptorsError on a type/size mismatch.
std::vector<FeatureMatch> MatchDescriptors(const cv::Mat& query, const cv::Mat& train,
                                           const MatchOptions& options = {});

// The same against a prebuilt index over `train` (a database searched many times). `train` must
// be the matrix the index was built from; it is used for the mutual check.
std::vector<FeatureMatch> MatchDescriptors(const cv::Mat& query, const NearestNeighborIndex& train_index,
                                           const cv::Mat& train, const MatchOptions& options = {});

}  // namespace robotd::perception
