#include "perception/support/vt_synthetic_descriptors.h"

#include <algorithm>

namespace robotd::test_support {

cv::Mat MakeHierarchicalCenters(int groups, int per_group, double sub_spread, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(70, 185);
  std::normal_distribution<double> spread(0, sub_spread > 0 ? sub_spread : 1.0);
  cv::Mat centers(groups * per_group, 128, CV_32F);
  for (int g = 0; g < groups; ++g) {
    std::vector<double> group(128);
    for (double& value : group) value = uniform(rng);
    for (int s = 0; s < per_group; ++s) {
      float* row = centers.ptr<float>(g * per_group + s);
      for (int j = 0; j < 128; ++j)
        row[j] = static_cast<float>(std::clamp(group[j] + (sub_spread > 0 ? spread(rng) : 0.0), 0.0, 255.0));
    }
  }
  return centers;
}

cv::Mat SampleAround(const cv::Mat& centers, int cluster, int count, double noise, std::mt19937_64& rng) {
  std::normal_distribution<double> gaussian(0, noise);
  cv::Mat samples(count, 128, CV_8U);
  const float* center = centers.ptr<float>(cluster);
  for (int i = 0; i < count; ++i) {
    uint8_t* row = samples.ptr<uint8_t>(i);
    for (int j = 0; j < 128; ++j) row[j] = cv::saturate_cast<uint8_t>(center[j] + gaussian(rng));
  }
  return samples;
}

LabelledDescriptors SampleAllClusters(const cv::Mat& centers, int per_cluster, double noise, uint64_t seed) {
  std::mt19937_64 rng(seed);
  LabelledDescriptors result;
  std::vector<cv::Mat> blocks;
  for (int c = 0; c < centers.rows; ++c) {
    blocks.push_back(SampleAround(centers, c, per_cluster, noise, rng));
    result.cluster.insert(result.cluster.end(), per_cluster, c);
  }
  cv::vconcat(blocks, result.descriptors);
  return result;
}

}  // namespace robotd::test_support
