#pragma once
// k-nearest-neighbour classification of a vocabulary-tree query (thesis ch. 6: "the class of the
// object in the query image is determined as the dominant one in the k nearest neighbors") and
// the ratio filter of eq. 6.7 that rejects queries without a clear winner.
#include <cstdint>
#include <span>

#include "perception/vocabulary_tree/vocabulary_database.h"

namespace robotd::perception {

struct NearestNeighborOptions {
  int neighbors = 5;                // k; thesis 6.2: 1 best on segmented images, 4-5 the best
                                    // recall / false-positive balance on unsegmented ones
  bool weight_by_distance = false;  // vote d_1 / d_j instead of 1 (thesis Figs. 6.10-6.11:
                                    // slightly lower recall, more stable as k grows)

  void Check() const;  // throws std::invalid_argument naming the field
};

struct NearestNeighborClassification {
  bool has_class = false;         // false when the ranking was empty
  uint32_t class_index = 0;       // into VocabularyDatabase::classes()
  double first_votes = 0;         // V_1 of eq. 6.7
  double second_votes = 0;        // V_2 of eq. 6.7 (0 when only one class was voted)
  uint32_t nearest_document = 0;  // the closest neighbour of the winning class
  double nearest_distance = 0;    // its distance (eq. 6.3)
};

// Votes among the first `options.neighbors` entries of `ranked` (closest first, as
// VocabularyDatabase::Query returns them). Equal votes go to the class with the closer
// neighbour. Throws std::invalid_argument for neighbors < 1.
NearestNeighborClassification ClassifyNearestNeighbors(std::span<const ScoredDocument> ranked,
                                                       const VocabularyDatabase& database,
                                                       const NearestNeighborOptions& options);

// eq. 6.7: keeps a classification only when V_2 < delta * V_1, delta in [0, 1] (thesis: 0.8 cut
// about 500 false positives per image for 5% recall, 0.5 cut 1500 for 11%). Throws
// std::invalid_argument for delta outside [0, 1].
bool PassesRatioFilter(const NearestNeighborClassification& classification, double delta);

}  // namespace robotd::perception
