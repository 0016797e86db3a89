// Descriptor matching benchmark (issue 5): 2,000 query descriptors against 20,000 database
// descriptors, exact brute force versus the approximate kd-forest: time per query set and recall
// of the true nearest neighbour. Descriptors are real SIFT vectors (DoG on opencv-doc photos);
// "related" queries come from perspective-warped, noisy renderings of database photos (the robot
// case: most queries have a true match), "unrelated" ones from photos not in the database.
// Single thread. Prints markdown tables.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "perception/features/detect_features.h"
#include "perception/matching/descriptor_matching.h"
#include "perception/matching/nearest_neighbors.h"

namespace {

using namespace robotd::perception;

constexpr int kDatabaseSize = 20000;
constexpr int kQueryCount = 2000;

const char* kPhotos[] = {
    "aero1.jpg",   "baboon.jpg",       "building.jpg",         "fruits.jpg",    "home.jpg",
    "leuvenA.jpg", "messi5.jpg",       "starry_night.jpg",     "stuff.jpg",     "board.jpg",
    "aloeL.jpg",   "basketball1.png",  "squirrel_cls.jpg",     "butterfly.jpg", "orange.jpg",
    "left.jpg",    "box_in_scene.png", "Blender_Suzanne1.jpg", "aero3.jpg",     "leuvenB.jpg"};

cv::Mat To640x480(const cv::Mat& image) {
  const double scale = std::max(640.0 / image.cols, 480.0 / image.rows);
  cv::Mat resized;
  cv::resize(image, resized, cv::Size(), scale, scale, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  return resized(cv::Rect((resized.cols - 640) / 2, (resized.rows - 480) / 2, 640, 480)).clone();
}

cv::Mat RenderFrame(const cv::Mat& photo, int seed) {
  cv::RNG rng(static_cast<uint64_t>(seed) * 7919 + 17);
  const std::vector<cv::Point2f> from = {{0, 0}, {639, 0}, {639, 479}, {0, 479}};
  std::vector<cv::Point2f> to;
  for (const cv::Point2f& p : from)
    to.emplace_back(p.x + rng.uniform(-60.f, 60.f), p.y + rng.uniform(-40.f, 40.f));
  cv::Mat warped;
  cv::warpPerspective(photo, warped, cv::getPerspectiveTransform(from, to), photo.size(), cv::INTER_LINEAR,
                      cv::BORDER_REFLECT);
  cv::Mat noise(warped.size(), CV_16SC1), noisy;
  rng.fill(noise, cv::RNG::NORMAL, 0, 3);
  warped.convertTo(noisy, CV_16S);
  noisy += noise;
  noisy.convertTo(warped, CV_8U);
  return warped;
}

// Up to `count` rows of `from`, chosen at random with a fixed seed.
cv::Mat SampleRows(const cv::Mat& from, int count, uint64_t seed) {
  std::vector<int> rows(from.rows);
  std::iota(rows.begin(), rows.end(), 0);
  cv::RNG rng(seed);
  for (int i = from.rows - 1; i > 0; --i) std::swap(rows[i], rows[rng.uniform(0, i + 1)]);
  rows.resize(std::min(count, from.rows));
  cv::Mat sample(static_cast<int>(rows.size()), from.cols, from.type());
  for (size_t i = 0; i < rows.size(); ++i) from.row(rows[i]).copyTo(sample.row(static_cast<int>(i)));
  return sample;
}

double Seconds(std::chrono::steady_clock::duration d) { return std::chrono::duration<double>(d).count(); }

template <typename F>
double BestOf(int runs, F&& run) {
  double best = 1e30;
  for (int r = 0; r < runs; ++r) {
    const auto start = std::chrono::steady_clock::now();
    run();
    best = std::min(best, Seconds(std::chrono::steady_clock::now() - start));
  }
  return best;
}

// Share of exact ratio-test matches (0.8) that the approximate search also returns.
double MatchRecall(const Neighbors& exact, const Neighbors& approximate) {
  int exact_matches = 0, kept = 0;
  for (int q = 0; q < exact.indices.rows; ++q) {
    if (!(exact.distances.at<float>(q, 0) < 0.8f * exact.distances.at<float>(q, 1))) continue;
    ++exact_matches;
    if (approximate.indices.at<int>(q, 0) == exact.indices.at<int>(q, 0) &&
        approximate.distances.at<float>(q, 0) < 0.8f * approximate.distances.at<float>(q, 1)) {
      ++kept;
    }
  }
  return exact_matches ? static_cast<double>(kept) / exact_matches : 1.0;
}

}  // namespace

int main() {
  cv::setNumThreads(1);
  const std::string data = ROBOTD_OPENCV_DATA_DIR;
  cv::Mat database(0, kSiftDimensions, CV_32F), related(0, kSiftDimensions, CV_32F),
      unrelated(0, kSiftDimensions, CV_32F);
  for (int i = 0; i < static_cast<int>(std::size(kPhotos)); ++i) {
    const cv::Mat photo = cv::imread(data + "/" + kPhotos[i], cv::IMREAD_GRAYSCALE);
    if (photo.empty()) continue;
    const cv::Mat frame = To640x480(photo);
    if (database.rows < kDatabaseSize) {
      database.push_back(DetectFeatures(frame, "D").descriptors);
      related.push_back(DetectFeatures(RenderFrame(frame, i), "D").descriptors);
    } else {
      unrelated.push_back(DetectFeatures(frame, "D").descriptors);
    }
  }
  if (database.rows < kDatabaseSize || related.rows < kQueryCount) {
    std::fprintf(stderr, "not enough descriptors (%d database, %d queries); install opencv-doc\n",
                 database.rows, related.rows);
    return 1;
  }
  database = database.rowRange(0, kDatabaseSize).clone();
  struct QuerySet {
    const char* name;
    cv::Mat queries;
  };
  std::vector<QuerySet> query_sets = {{"related", SampleRows(related, kQueryCount, 1)}};
  if (unrelated.rows >= kQueryCount)
    query_sets.push_back({"unrelated", SampleRows(unrelated, kQueryCount, 2)});

  std::printf("## Matching %d x %d SIFT descriptors (128-D float), single thread, k = 2\n\n", kQueryCount,
              kDatabaseSize);
  const auto exact = BuildNearestNeighborIndex(database, {NeighborSearchKind::kExact});
  for (const QuerySet& set : query_sets) {
    Neighbors truth;
    const double exact_s = BestOf(3, [&] { truth = exact->Search(set.queries, 2); });
    cv::BFMatcher opencv_bf(cv::NORM_L2);
    std::vector<std::vector<cv::DMatch>> opencv_matches;
    const double opencv_s = BestOf(1, [&] { opencv_bf.knnMatch(set.queries, database, opencv_matches, 2); });
    int ratio_matches = 0;
    for (int q = 0; q < truth.indices.rows; ++q) {
      if (truth.distances.at<float>(q, 0) < 0.8f * truth.distances.at<float>(q, 1)) ++ratio_matches;
    }
    std::printf("### %s queries (%d of %d pass the 0.8 ratio test exactly)\n\n", set.name, ratio_matches,
                set.queries.rows);
    std::printf("| search | build ms | query ms | speed-up vs exact | NN recall | ratio-match recall |\n");
    std::printf("|---|---:|---:|---:|---:|---:|\n");
    std::printf("| exact (ours, Eigen GEMM) | 0 | %.1f | 1.0x | 100.0%% | 100.0%% |\n", 1e3 * exact_s);
    std::printf("| exact (OpenCV BFMatcher) | 0 | %.1f | %.2fx | - | - |\n", 1e3 * opencv_s,
                exact_s / opencv_s);
    for (int trees : {1, 2, 4, 8}) {
      for (int checks : {16, 32, 64, 128, 256, 512}) {
        NeighborSearchOptions options;
        options.kind = NeighborSearchKind::kKdForest;
        options.kd_trees = trees;
        options.checks = checks;
        std::unique_ptr<NearestNeighborIndex> forest;
        const double build_s = BestOf(1, [&] { forest = BuildNearestNeighborIndex(database, options); });
        Neighbors approximate;
        const double query_s = BestOf(3, [&] { approximate = forest->Search(set.queries, 2); });
        std::printf("| kd-forest %d trees, %d checks | %.0f | %.1f | %.1fx | %.1f%% | %.1f%% |\n", trees,
                    checks, 1e3 * build_s, 1e3 * query_s, exact_s / query_s,
                    100 * NearestNeighborRecall(truth, approximate), 100 * MatchRecall(truth, approximate));
        std::fflush(stdout);
      }
    }
    std::printf("\n");
  }
  return 0;
}
