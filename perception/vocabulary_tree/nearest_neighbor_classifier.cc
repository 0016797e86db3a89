#include "perception/vocabulary_tree/nearest_neighbor_classifier.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/options_check.h"

namespace robotd::perception {

void NearestNeighborOptions::Check() const {
  OptionsCheck("NearestNeighborOptions").AtLeast("neighbors", neighbors, 1);
}

NearestNeighborClassification ClassifyNearestNeighbors(std::span<const ScoredDocument> ranked,
                                                       const VocabularyDatabase& database,
                                                       const NearestNeighborOptions& options) {
  options.Check();
  NearestNeighborClassification result;
  const size_t count = std::min(ranked.size(), static_cast<size_t>(options.neighbors));
  if (count == 0) return result;

  struct ClassTally {
    uint32_t class_index;
    double votes;
    size_t first_rank;  // rank of the class's closest neighbour
  };
  std::vector<ClassTally> tallies;
  // A tiny epsilon keeps an exact match (distance 0) from taking every weight.
  constexpr double kEpsilon = 1e-9;
  const double closest = ranked[0].distance;
  for (size_t rank = 0; rank < count; ++rank) {
    const uint32_t class_index = database.class_of(ranked[rank].document);
    const double vote =
        options.weight_by_distance ? (closest + kEpsilon) / (ranked[rank].distance + kEpsilon) : 1.0;
    auto tally = std::find_if(tallies.begin(), tallies.end(),
                              [&](const ClassTally& t) { return t.class_index == class_index; });
    if (tally == tallies.end()) {
      tallies.push_back({class_index, vote, rank});
    } else {
      tally->votes += vote;
    }
  }
  std::sort(tallies.begin(), tallies.end(), [](const ClassTally& a, const ClassTally& b) {
    return a.votes > b.votes || (a.votes == b.votes && a.first_rank < b.first_rank);
  });
  result.has_class = true;
  result.class_index = tallies[0].class_index;
  result.first_votes = tallies[0].votes;
  result.second_votes = tallies.size() > 1 ? tallies[1].votes : 0.0;
  result.nearest_document = ranked[tallies[0].first_rank].document;
  result.nearest_distance = ranked[tallies[0].first_rank].distance;
  return result;
}

bool PassesRatioFilter(const NearestNeighborClassification& classification, double delta) {
  if (!(delta >= 0.0 && delta <= 1.0)) {
    throw std::invalid_argument("PassesRatioFilter: delta must be in [0, 1] (got " + std::to_string(delta) +
                                ")");
  }
  return classification.has_class && classification.second_votes < delta * classification.first_votes;
}

}  // namespace robotd::perception
