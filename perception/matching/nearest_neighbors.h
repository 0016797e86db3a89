#pragma once
// k-nearest-neighbour search over descriptor rows in Euclidean (L2) distance: an exact brute
// force and an approximate randomized kd-forest (OpenCV FLANN, Muja & Lowe 2009). Both answer the
// same query so matching code does not care which one it uses.
#include <memory>
#include <opencv2/core.hpp>
#include <stdexcept>

namespace robotd::perception {

class InvalidDescriptorsError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// The k nearest database rows of every query row, nearest first. Rows with fewer than k
// database entries (or approximate misses) hold index -1 and distance +infinity.
struct Neighbors {
  cv::Mat indices;    // queries x k, CV_32S, database row indices
  cv::Mat distances;  // queries x k, CV_32F, Euclidean distance (not squared)
};

enum class NeighborSearchKind {
  kExact,     // brute force, blocked matrix products (SIMD through Eigen), single thread
  kKdForest,  // approximate: randomized kd-trees with a bounded number of leaf checks
};

struct NeighborSearchOptions {
  NeighborSearchKind kind = NeighborSearchKind::kExact;
  int kd_trees = 4;  // randomized kd-trees in the forest (FLANN default, Muja & Lowe 2009)
  // Leaves visited per query; more = slower and closer to exact. 32 keeps ~96% of the exact
  // ratio-test matches at ~10x the exact speed on 2,000 x 20,000 SIFT (docs/features.md).
  int checks = 32;
  unsigned seed = 0;  // seeds the random split dimensions of the forest (repeatable builds)

  void Check() const;  // throws std::invalid_argument naming the field
};

// An immutable index over a descriptor matrix (CV_32F, one row per descriptor). The index keeps
// its own reference to the matrix data; the caller must not modify it afterwards.
class NearestNeighborIndex {
 public:
  virtual ~NearestNeighborIndex() = default;
  // Throws InvalidDescriptorsError when queries are not CV_32F with the index's column count.
  virtual Neighbors Search(const cv::Mat& queries, int k) const = 0;
  virtual int size() const = 0;
  virtual int dimensions() const = 0;
};

// Throws InvalidDescriptorsError for a matrix that is not CV_32F single-channel or has no columns.
// An empty (0-row) matrix is allowed: every search then returns -1 / +infinity.
std::unique_ptr<NearestNeighborIndex> BuildNearestNeighborIndex(const cv::Mat& descriptors,
                                                                const NeighborSearchOptions& options = {});

// Share of queries whose approximate first neighbour is the exact first neighbour (the recall
// figure of the matching benchmark). Both must come from the same queries.
double NearestNeighborRecall(const Neighbors& exact, const Neighbors& approximate);

}  // namespace robotd::perception
