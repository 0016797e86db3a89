#include "perception/matching/nearest_neighbors.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/flann.hpp>
#include <string>
#include <vector>

#include "core/options_check.h"

namespace robotd::perception {

namespace {

constexpr float kInfinity = std::numeric_limits<float>::infinity();

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstRowMap = Eigen::Map<const RowMatrix, Eigen::Unaligned, Eigen::OuterStride<>>;

void ValidateDescriptors(const cv::Mat& descriptors, const char* what) {
  if (descriptors.type() != CV_32FC1) {
    throw InvalidDescriptorsError(std::string(what) + ": descriptors must be CV_32FC1, got " +
                                  cv::typeToString(descriptors.type()));
  }
  if (descriptors.dims != 2 || descriptors.cols <= 0) {
    throw InvalidDescriptorsError(std::string(what) +
                                  ": descriptors must be a matrix with at least one column");
  }
}

void ValidateQueries(const cv::Mat& queries, int dimensions, int k, const char* what) {
  if (queries.rows > 0 || queries.cols > 0) ValidateDescriptors(queries, what);
  if (queries.rows > 0 && queries.cols != dimensions) {
    throw InvalidDescriptorsError(std::string(what) + ": queries have " + std::to_string(queries.cols) +
                                  " columns but the index has " + std::to_string(dimensions));
  }
  if (k < 1) throw std::invalid_argument(std::string(what) + ": k must be >= 1, got " + std::to_string(k));
}

Neighbors EmptyNeighbors(int rows, int k) {
  Neighbors result;
  result.indices = cv::Mat(rows, k, CV_32S, cv::Scalar(-1));
  result.distances = cv::Mat(rows, k, CV_32F, cv::Scalar(kInfinity));
  return result;
}

ConstRowMap MapRows(const cv::Mat& m) {
  return ConstRowMap(m.ptr<float>(), m.rows, m.cols,
                     Eigen::OuterStride<>(static_cast<Eigen::Index>(m.step1())));
}

// Exact search: ||q - t||^2 = ||q||^2 + ||t||^2 - 2 q.t, with the dot products of a block of
// queries against a block of database rows as one matrix product (vectorized by Eigen).
class BruteForceIndex final : public NearestNeighborIndex {
 public:
  explicit BruteForceIndex(const cv::Mat& data) : data_(data) {
    squared_norms_.resize(data_.rows);
    for (int row = 0; row < data_.rows; ++row) {
      const float* v = data_.ptr<float>(row);
      double sum = 0;
      for (int c = 0; c < data_.cols; ++c) sum += static_cast<double>(v[c]) * v[c];
      squared_norms_[row] = static_cast<float>(sum);
    }
  }

  Neighbors Search(const cv::Mat& queries, int k) const override {
    ValidateQueries(queries, dimensions(), k, "BruteForceIndex::Search");
    Neighbors result = EmptyNeighbors(queries.rows, k);
    if (queries.rows == 0 || data_.rows == 0) return result;
    constexpr int kQueryBlock = 256;
    constexpr int kTrainBlock = 2048;
    const ConstRowMap all_queries = MapRows(queries);
    const ConstRowMap all_train = MapRows(data_);
    Eigen::MatrixXf dots;  // column-major: train x query, so one query's distances are contiguous
    std::vector<float> best_squared(static_cast<size_t>(k));
    std::vector<int> best_index(static_cast<size_t>(k));
    for (int q0 = 0; q0 < queries.rows; q0 += kQueryBlock) {
      const int q_count = std::min(kQueryBlock, queries.rows - q0);
      // Running best k per query in this query block, as squared distances.
      std::vector<float> block_squared(static_cast<size_t>(q_count) * k, kInfinity);
      std::vector<int> block_index(static_cast<size_t>(q_count) * k, -1);
      std::vector<float> query_norms(q_count);
      for (int i = 0; i < q_count; ++i) query_norms[i] = all_queries.row(q0 + i).squaredNorm();
      for (int t0 = 0; t0 < data_.rows; t0 += kTrainBlock) {
        const int t_count = std::min(kTrainBlock, data_.rows - t0);
        dots.noalias() = all_train.middleRows(t0, t_count) * all_queries.middleRows(q0, q_count).transpose();
        for (int i = 0; i < q_count; ++i) {
          float* squared = &block_squared[static_cast<size_t>(i) * k];
          int* index = &block_index[static_cast<size_t>(i) * k];
          const float* dot = dots.col(i).data();
          const float qn = query_norms[i];
          float worst = squared[k - 1];
          for (int j = 0; j < t_count; ++j) {
            const float d2 = qn + squared_norms_[t0 + j] - 2 * dot[j];
            if (d2 >= worst) continue;
            int slot = k - 1;
            while (slot > 0 && squared[slot - 1] > d2) {
              squared[slot] = squared[slot - 1];
              index[slot] = index[slot - 1];
              --slot;
            }
            squared[slot] = d2;
            index[slot] = t0 + j;
            worst = squared[k - 1];
          }
        }
      }
      for (int i = 0; i < q_count; ++i) {
        float* distances = result.distances.ptr<float>(q0 + i);
        int* indices = result.indices.ptr<int>(q0 + i);
        for (int slot = 0; slot < k; ++slot) {
          const float d2 = block_squared[static_cast<size_t>(i) * k + slot];
          indices[slot] = block_index[static_cast<size_t>(i) * k + slot];
          // Rounding can make the expanded form slightly negative for identical vectors.
          distances[slot] = indices[slot] < 0 ? kInfinity : std::sqrt(std::max(d2, 0.0f));
        }
      }
    }
    return result;
  }

  int size() const override { return data_.rows; }
  int dimensions() const override { return data_.cols; }

 private:
  cv::Mat data_;
  std::vector<float> squared_norms_;
};

// Approximate search with OpenCV's FLANN randomized kd-forest.
class KdForestIndex final : public NearestNeighborIndex {
 public:
  KdForestIndex(const cv::Mat& data, const NeighborSearchOptions& options)
      : data_(data.isContinuous() ? data : data.clone()), checks_(options.checks) {
    if (data_.rows == 0) return;
    // FLANN draws its split dimensions from OpenCV's thread-local RNG; seed it for a repeatable
    // forest and restore it so the caller's random stream is untouched.
    const cv::RNG saved = cv::theRNG();
    cv::theRNG() = cv::RNG(options.seed);
    index_ = std::make_unique<cv::flann::Index>(data_, cv::flann::KDTreeIndexParams(options.kd_trees),
                                                cvflann::FLANN_DIST_L2);
    cv::theRNG() = saved;
  }

  Neighbors Search(const cv::Mat& queries, int k) const override {
    ValidateQueries(queries, dimensions(), k, "KdForestIndex::Search");
    Neighbors result = EmptyNeighbors(queries.rows, k);
    if (queries.rows == 0 || data_.rows == 0) return result;
    const int available = std::min(k, data_.rows);
    cv::Mat indices(queries.rows, available, CV_32S), squared(queries.rows, available, CV_32F);
    const cv::Mat continuous_queries = queries.isContinuous() ? queries : queries.clone();
    index_->knnSearch(continuous_queries, indices, squared, available, cv::flann::SearchParams(checks_));
    for (int row = 0; row < queries.rows; ++row) {
      for (int slot = 0; slot < available; ++slot) {
        const int index = indices.at<int>(row, slot);
        if (index < 0 || index >= data_.rows) continue;
        result.indices.at<int>(row, slot) = index;
        result.distances.at<float>(row, slot) = std::sqrt(std::max(squared.at<float>(row, slot), 0.0f));
      }
    }
    return result;
  }

  int size() const override { return data_.rows; }
  int dimensions() const override { return data_.cols; }

 private:
  cv::Mat data_;
  int checks_;
  std::unique_ptr<cv::flann::Index> index_;  // knnSearch does not modify the forest
};

}  // namespace

void NeighborSearchOptions::Check() const {
  OptionsCheck("NeighborSearchOptions")
      .That(kind == NeighborSearchKind::kExact || kind == NeighborSearchKind::kKdForest, "kind",
            "must be kExact or kKdForest, got " + std::to_string(static_cast<int>(kind)))
      .AtLeast("kd_trees", kd_trees, 1)
      .AtLeast("checks", checks, 1);
}

std::unique_ptr<NearestNeighborIndex> BuildNearestNeighborIndex(const cv::Mat& descriptors,
                                                                const NeighborSearchOptions& options) {
  options.Check();
  ValidateDescriptors(descriptors, "BuildNearestNeighborIndex");
  switch (options.kind) {
    case NeighborSearchKind::kExact:
      return std::make_unique<BruteForceIndex>(descriptors);
    case NeighborSearchKind::kKdForest:
      return std::make_unique<KdForestIndex>(descriptors, options);
  }
  throw std::invalid_argument("BuildNearestNeighborIndex: unknown search kind");
}

double NearestNeighborRecall(const Neighbors& exact, const Neighbors& approximate) {
  if (exact.indices.rows != approximate.indices.rows || exact.indices.cols < 1 ||
      approximate.indices.cols < 1) {
    throw std::invalid_argument("NearestNeighborRecall: neighbour tables of different queries");
  }
  if (exact.indices.rows == 0) return 1.0;
  int hits = 0;
  for (int row = 0; row < exact.indices.rows; ++row) {
    const int truth = exact.indices.at<int>(row, 0);
    const int found = approximate.indices.at<int>(row, 0);
    // A different row at the same distance (duplicate descriptors) is an equally true neighbour.
    if (found == truth || (found >= 0 && approximate.distances.at<float>(row, 0) <=
                                             exact.distances.at<float>(row, 0) * (1 + 1e-6f) + 1e-7f)) {
      ++hits;
    }
  }
  return static_cast<double>(hits) / exact.indices.rows;
}

}  // namespace robotd::perception
