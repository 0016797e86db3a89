#include "perception/vocabulary_tree/vocabulary_tree_training.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <mutex>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/options_check.h"
#include "perception/vocabulary_tree/internal/descriptor_distance.h"

namespace robotd::perception {

namespace {

using internal::kDescriptorLength;
using internal::SquaredDistance128;

uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Runs body(begin, end) on `threads` contiguous chunks of [0, count).
template <typename Body>
void ParallelFor(int threads, size_t count, const Body& body) {
  if (threads <= 1 || count < 4 * static_cast<size_t>(threads)) {
    body(size_t{0}, count);
    return;
  }
  const size_t chunk = (count + threads - 1) / threads;
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) {
    const size_t begin = t * chunk;
    const size_t end = std::min(count, begin + chunk);
    if (begin < end) workers.emplace_back([&body, begin, end] { body(begin, end); });
  }
  body(size_t{0}, std::min(chunk, count));
  for (std::thread& worker : workers) worker.join();
}

// The descriptors of one node: a contiguous range of the permutation `order`.
template <typename T>
class NodeClustering {
 public:
  NodeClustering(const cv::Mat& data, uint32_t* points, size_t count, int threads)
      : data_(data), points_(points), count_(count), threads_(threads) {}

  // k-means++ seeding then Lloyd iterations; partitions points_ by child and returns the centres
  // (children x 128) and each child's descriptor count. Fewer than k children when the data
  // hold fewer than k distinct values or a cluster ends empty.
  void Run(int k, int candidates, int max_iterations, uint64_t seed, bool round_to_uint8,
           std::vector<float>& centers, std::vector<size_t>& child_sizes) {
    std::mt19937_64 rng(seed);
    SeedPlusPlus(k, candidates, rng, centers);
    std::vector<uint16_t> labels(count_, 0);
    Assign(centers, labels);
    for (int iteration = 0; iteration < max_iterations; ++iteration) {
      UpdateMeans(labels, centers);
      if (!Assign(centers, labels)) break;
    }
    if (round_to_uint8) {
      // The stored centres are rounded; assign with those so that every training descriptor
      // descends to the child it was clustered into.
      for (float& value : centers) value = std::clamp(std::round(value), 0.0f, 255.0f);
      Assign(centers, labels);
    }
    DropEmpty(labels, centers);
    Partition(labels, centers.size() / kDescriptorLength, child_sizes);
  }

 private:
  const T* Row(size_t i) const { return data_.ptr<T>(static_cast<int>(points_[i])); }

  void SeedPlusPlus(int k, int candidates, std::mt19937_64& rng, std::vector<float>& centers) {
    centers.clear();
    auto add_center = [&](size_t i) {
      const T* row = Row(i);
      for (int j = 0; j < kDescriptorLength; ++j) centers.push_back(static_cast<float>(row[j]));
    };
    add_center(std::uniform_int_distribution<size_t>(0, count_ - 1)(rng));
    std::vector<float> nearest(count_);
    ParallelFor(threads_, count_, [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i) nearest[i] = SquaredDistance128(Row(i), centers.data());
    });
    for (int c = 1; c < k; ++c) {
      double total = 0;
      size_t last_positive = count_;
      for (size_t i = 0; i < count_; ++i) {
        total += nearest[i];
        if (nearest[i] > 0) last_positive = i;
      }
      if (last_positive == count_) break;  // every descriptor equals a centre already
      // D^2 sampling: a descriptor is drawn with probability proportional to its squared
      // distance to the nearest centre chosen so far. Greedy variant: of `candidates` draws keep
      // the one that lowers the total squared distance most, which rarely puts two seeds in one
      // natural cluster (plain k-means++ does that often enough to merge clusters for good).
      size_t best_pick = last_positive;
      double best_potential = std::numeric_limits<double>::infinity();
      std::vector<float> best_nearest;
      std::vector<float> trial(count_);
      for (int t = 0; t < candidates; ++t) {
        const double target = std::uniform_real_distribution<double>(0, total)(rng);
        size_t pick = last_positive;
        double running = 0;
        for (size_t i = 0; i < count_; ++i) {
          running += nearest[i];
          if (running > target && nearest[i] > 0) {
            pick = i;
            break;
          }
        }
        const T* candidate = Row(pick);
        ParallelFor(threads_, count_, [&](size_t begin, size_t end) {
          for (size_t i = begin; i < end; ++i)
            trial[i] = std::min(nearest[i], SquaredDistance128(Row(i), candidate));
        });
        double potential = 0;
        for (float value : trial) potential += value;
        if (potential < best_potential) {
          best_potential = potential;
          best_pick = pick;
          best_nearest.swap(trial);
          trial.resize(count_);
        }
      }
      add_center(best_pick);
      nearest.swap(best_nearest);
    }
  }

  // Nearest-centre assignment; returns whether any label changed.
  bool Assign(const std::vector<float>& centers, std::vector<uint16_t>& labels) {
    const size_t clusters = centers.size() / kDescriptorLength;
    std::atomic<bool> changed{false};
    ParallelFor(threads_, count_, [&](size_t begin, size_t end) {
      bool any = false;
      for (size_t i = begin; i < end; ++i) {
        const T* row = Row(i);
        uint16_t best = 0;
        float best_distance = std::numeric_limits<float>::infinity();
        for (size_t c = 0; c < clusters; ++c) {
          const float distance = SquaredDistance128(row, &centers[c * kDescriptorLength]);
          if (distance < best_distance) {
            best_distance = distance;
            best = static_cast<uint16_t>(c);
          }
        }
        any = any || labels[i] != best;
        labels[i] = best;
      }
      if (any) changed.store(true, std::memory_order_relaxed);
    });
    return changed.load();
  }

  // Means summed in descriptor order (not per thread) so the result is thread-count independent.
  void UpdateMeans(const std::vector<uint16_t>& labels, std::vector<float>& centers) const {
    const size_t clusters = centers.size() / kDescriptorLength;
    std::vector<double> sums(centers.size(), 0.0);
    std::vector<size_t> counts(clusters, 0);
    for (size_t i = 0; i < count_; ++i) {
      const T* row = Row(i);
      double* sum = &sums[size_t{labels[i]} * kDescriptorLength];
      for (int j = 0; j < kDescriptorLength; ++j) sum[j] += row[j];
      ++counts[labels[i]];
    }
    for (size_t c = 0; c < clusters; ++c) {
      if (counts[c] == 0) continue;  // an empty cluster keeps its centre and is dropped at the end
      for (int j = 0; j < kDescriptorLength; ++j) {
        centers[c * kDescriptorLength + j] = static_cast<float>(sums[c * kDescriptorLength + j] / counts[c]);
      }
    }
  }

  void DropEmpty(std::vector<uint16_t>& labels, std::vector<float>& centers) const {
    const size_t clusters = centers.size() / kDescriptorLength;
    std::vector<size_t> counts(clusters, 0);
    for (uint16_t label : labels) ++counts[label];
    std::vector<uint16_t> remap(clusters, 0);
    size_t kept = 0;
    for (size_t c = 0; c < clusters; ++c) {
      if (counts[c] == 0) continue;
      remap[c] = static_cast<uint16_t>(kept);
      std::copy_n(&centers[c * kDescriptorLength], kDescriptorLength, &centers[kept * kDescriptorLength]);
      ++kept;
    }
    centers.resize(kept * kDescriptorLength);
    for (uint16_t& label : labels) label = remap[label];
  }

  // Stable counting sort of the node's range by child.
  void Partition(const std::vector<uint16_t>& labels, size_t clusters, std::vector<size_t>& child_sizes) {
    child_sizes.assign(clusters, 0);
    for (uint16_t label : labels) ++child_sizes[label];
    std::vector<size_t> offsets(clusters, 0);
    for (size_t c = 1; c < clusters; ++c) offsets[c] = offsets[c - 1] + child_sizes[c - 1];
    std::vector<uint32_t> sorted(count_);
    for (size_t i = 0; i < count_; ++i) sorted[offsets[labels[i]]++] = points_[i];
    std::copy(sorted.begin(), sorted.end(), points_);
  }

  const cv::Mat& data_;
  uint32_t* points_;
  size_t count_;
  int threads_;
};

struct PendingNode {
  uint32_t node = 0;
  size_t begin = 0;
  size_t end = 0;
};

struct SplitResult {
  std::vector<float> centers;
  std::vector<size_t> child_sizes;
};

void Validate(const cv::Mat& descriptors, const VocabularyTrainingOptions& options) {
  options.Check();
  if (descriptors.empty()) throw std::invalid_argument("TrainVocabularyTree: no descriptors");
  if (descriptors.cols != kDescriptorLength || descriptors.channels() != 1 ||
      (descriptors.depth() != CV_8U && descriptors.depth() != CV_32F)) {
    throw std::invalid_argument("TrainVocabularyTree: descriptors must be N x 128 CV_8U or CV_32F (got " +
                                std::to_string(descriptors.rows) + " x " + std::to_string(descriptors.cols) +
                                ", type " + std::to_string(descriptors.type()) + ")");
  }
  if (static_cast<uint64_t>(descriptors.rows) >= std::numeric_limits<uint32_t>::max()) {
    throw std::invalid_argument("TrainVocabularyTree: more than 2^32 descriptors");
  }
  if (options.centers == CenterStorage::kUint8 && descriptors.depth() == CV_32F) {
    double low = 0, high = 0;
    cv::minMaxLoc(descriptors, &low, &high);
    if (low < 0 || high > 255) {
      throw std::invalid_argument(
          "TrainVocabularyTree: uint8 centres need descriptor values in [0, 255] (got [" +
          std::to_string(low) + ", " + std::to_string(high) + "])");
    }
  }
}

template <typename T>
VocabularyTree Train(const cv::Mat& descriptors, const VocabularyTrainingOptions& options,
                     const TrainingProgressCallback& progress) {
  const size_t total = static_cast<size_t>(descriptors.rows);
  const int k = options.shape.branch_factor;
  const int depth = options.shape.depth;
  const int threads = options.num_threads > 0
                          ? options.num_threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  // scikit-learn's choice for greedy k-means++: 2 + ln k candidates per seed.
  const int seeding_candidates = options.seeding_candidates > 0
                                     ? options.seeding_candidates
                                     : 2 + static_cast<int>(std::log(static_cast<double>(k)));
  const bool uint8_centers = options.centers == CenterStorage::kUint8 ||
                             (options.centers == CenterStorage::kSameAsInput && descriptors.depth() == CV_8U);

  std::vector<uint32_t> order(total);
  std::iota(order.begin(), order.end(), 0u);
  std::vector<uint32_t> first_child{0};
  std::vector<uint16_t> child_count{0};
  std::vector<float> centers(kDescriptorLength, 0.0f);  // the root's row is unused

  auto report = [&](int level, size_t points_done) {
    if (!progress) return;
    progress({level, depth, (level + static_cast<double>(points_done) / total) / depth});
  };

  std::vector<PendingNode> pending{{0, 0, total}};
  for (int level = 0; level < depth && !pending.empty(); ++level) {
    std::vector<SplitResult> results(pending.size());
    auto split = [&](size_t index, int node_threads) {
      const PendingNode& node = pending[index];
      const size_t count = node.end - node.begin;
      if (count < static_cast<size_t>(k)) return;  // too few descriptors: stays a leaf
      NodeClustering<T> clustering(descriptors, order.data() + node.begin, count, node_threads);
      clustering.Run(k, seeding_candidates, options.max_iterations,
                     SplitMix64(options.seed ^ SplitMix64(node.node)), uint8_centers, results[index].centers,
                     results[index].child_sizes);
    };

    std::vector<size_t> small;
    std::atomic<size_t> points_done{0};
    for (size_t i = 0; i < pending.size(); ++i) {
      const size_t count = pending[i].end - pending[i].begin;
      if (count >= options.parallel_node_size && threads > 1) {
        split(i, threads);
        points_done += count;
        report(level, points_done);
      } else {
        small.push_back(i);
      }
    }
    // Small nodes run side by side, one thread each; this thread reports progress meanwhile.
    std::atomic<size_t> next{0};
    std::mutex mutex;
    std::condition_variable all_finished;
    int finished = 0;
    auto worker = [&] {
      for (size_t s = next++; s < small.size(); s = next++) {
        split(small[s], 1);
        points_done += pending[small[s]].end - pending[small[s]].begin;
      }
      std::lock_guard lock(mutex);
      ++finished;
      all_finished.notify_one();
    };
    if (threads <= 1 || small.size() <= 1) {
      worker();
    } else {
      std::vector<std::thread> workers;
      const int count = static_cast<int>(std::min<size_t>(threads, small.size()));
      for (int t = 0; t < count; ++t) workers.emplace_back(worker);
      // A progress callback may throw (a cancelled training): no more nodes are handed out, the
      // workers finish the ones they hold and are joined, then the exception goes on.
      std::exception_ptr failure;
      std::unique_lock lock(mutex);
      while (
          !all_finished.wait_for(lock, std::chrono::milliseconds(200), [&] { return finished == count; })) {
        lock.unlock();
        if (!failure) {
          try {
            report(level, points_done);
          } catch (...) {
            failure = std::current_exception();
            next = small.size();
          }
        }
        lock.lock();
      }
      lock.unlock();
      for (std::thread& thread : workers) thread.join();
      if (failure) std::rethrow_exception(failure);
    }
    report(level, points_done);

    // Children get breadth-first ids in the order of their parents.
    std::vector<PendingNode> next_level;
    for (size_t i = 0; i < pending.size(); ++i) {
      const SplitResult& result = results[i];
      if (result.child_sizes.size() < 2) continue;  // one distinct value: nothing to split
      first_child[pending[i].node] = static_cast<uint32_t>(child_count.size());
      child_count[pending[i].node] = static_cast<uint16_t>(result.child_sizes.size());
      size_t begin = pending[i].begin;
      for (size_t c = 0; c < result.child_sizes.size(); ++c) {
        const auto id = static_cast<uint32_t>(child_count.size());
        first_child.push_back(0);
        child_count.push_back(0);
        centers.insert(centers.end(),
                       result.centers.begin() + static_cast<std::ptrdiff_t>(c * kDescriptorLength),
                       result.centers.begin() + static_cast<std::ptrdiff_t>((c + 1) * kDescriptorLength));
        next_level.push_back({id, begin, begin + result.child_sizes[c]});
        begin += result.child_sizes[c];
      }
    }
    pending = std::move(next_level);
  }
  if (progress) progress({depth, depth, 1.0});

  if (uint8_centers) {
    std::vector<uint8_t> rounded(centers.size());
    for (size_t i = 0; i < centers.size(); ++i) {
      rounded[i] = static_cast<uint8_t>(std::clamp(std::lround(centers[i]), 0L, 255L));
    }
    return VocabularyTree::FromNodes(options.shape, std::move(first_child), std::move(child_count),
                                     std::move(rounded));
  }
  return VocabularyTree::FromNodes(options.shape, std::move(first_child), std::move(child_count),
                                   std::move(centers));
}

}  // namespace

void VocabularyTrainingOptions::Check() const {
  const OptionsCheck check("VocabularyTrainingOptions");
  check.InRange("shape.branch_factor", shape.branch_factor, 2, std::numeric_limits<uint16_t>::max())
      .InRange("shape.depth", shape.depth, 1, 64)
      .AtLeast("max_iterations", max_iterations, 1)
      .AtLeast("seeding_candidates", seeding_candidates, 0)
      .AtLeast("num_threads", num_threads, 0)
      .That(centers == CenterStorage::kSameAsInput || centers == CenterStorage::kUint8 ||
                centers == CenterStorage::kFloat32,
            "centers",
            "must be kSameAsInput, kUint8 or kFloat32, got " + std::to_string(static_cast<int>(centers)))
      .AtLeast("parallel_node_size", static_cast<double>(parallel_node_size), 1);
}

VocabularyTree TrainVocabularyTree(const cv::Mat& descriptors, const VocabularyTrainingOptions& options,
                                   const TrainingProgressCallback& progress) {
  Validate(descriptors, options);
  if (descriptors.depth() == CV_8U) return Train<uint8_t>(descriptors, options, progress);
  return Train<float>(descriptors, options, progress);
}

}  // namespace robotd::perception
