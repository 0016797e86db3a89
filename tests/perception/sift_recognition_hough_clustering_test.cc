#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "perception/sift_recognition/hough_clustering.h"

namespace robotd::perception {
namespace {

// Votes of features of view 0 seen under one similarity pose (scale, rotation, translation).
std::vector<PoseVote> ConsistentVotes(int count, double scale, double rotation, cv::Point2d t,
                                      uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> coordinate(0, 200), feature_scale(1.5, 8), orientation(-3, 3);
  std::vector<PoseVote> votes;
  for (int i = 0; i < count; ++i) {
    PoseVote vote;
    vote.view = 0;
    vote.model_position = cv::Point2f(coordinate(random), coordinate(random));
    vote.model_scale = feature_scale(random);
    vote.model_orientation_rad = orientation(random);
    const double c = std::cos(rotation), s = std::sin(rotation);
    vote.frame_position = cv::Point2f(scale * (c * vote.model_position.x - s * vote.model_position.y) + t.x,
                                      scale * (s * vote.model_position.x + c * vote.model_position.y) + t.y);
    vote.frame_scale = vote.model_scale * scale;
    vote.frame_orientation_rad = vote.model_orientation_rad + rotation;
    votes.push_back(vote);
  }
  return votes;
}

const std::vector<HoughViewGeometry> kViews{{{100, 100}, 200}, {{50, 50}, 100}};

TEST(HoughClustering, EachVoteGoesToSixteenBins) {
  const std::vector<PoseVote> votes = ConsistentVotes(1, 1.3, 0.4, {50, 20}, 1);
  HoughOptions options;
  options.min_votes = 1;
  options.non_maxima_suppression = false;
  EXPECT_EQ(ClusterPoseVotes(votes, kViews, options).size(), 16u);
}

TEST(HoughClustering, ConsistentMatchesFormTheLargestClusterAndNoiseDoesNot) {
  std::vector<PoseVote> votes = ConsistentVotes(25, 0.7, -1.0, {300, 120}, 2);
  std::mt19937_64 random(3);
  std::uniform_real_distribution<double> coordinate(0, 400), scale(1, 10), orientation(-3, 3);
  for (int i = 0; i < 60; ++i) {
    PoseVote noise;
    noise.view = i % 2;
    noise.model_position = cv::Point2f(coordinate(random), coordinate(random));
    noise.frame_position = cv::Point2f(coordinate(random), coordinate(random));
    noise.model_scale = scale(random), noise.frame_scale = scale(random);
    noise.model_orientation_rad = orientation(random), noise.frame_orientation_rad = orientation(random);
    votes.push_back(noise);
  }
  const std::vector<HoughCluster> clusters = ClusterPoseVotes(votes, kViews);
  ASSERT_FALSE(clusters.empty());
  EXPECT_EQ(clusters[0].view, 0u);
  EXPECT_GE(clusters[0].votes.size(), 20u);
  int consistent = 0;
  for (int v : clusters[0].votes) consistent += v < 25;
  EXPECT_GE(consistent, 20);
  // Scale 0.7 (log2 = -0.51) votes for the scale bins -2 and -1 (centres -1.5, -0.5).
  EXPECT_TRUE(clusters[0].scale_bin == -1 || clusters[0].scale_bin == -2) << clusters[0].scale_bin;
}

TEST(HoughClustering, NonMaximaSuppressionKeepsOneBinPerPose) {
  const std::vector<PoseVote> votes = ConsistentVotes(12, 1.0, 0.0, {10, 10}, 4);
  HoughOptions options;
  options.non_maxima_suppression = false;
  const size_t without = ClusterPoseVotes(votes, kViews, options).size();
  options.non_maxima_suppression = true;
  const std::vector<HoughCluster> with = ClusterPoseVotes(votes, kViews, options);
  EXPECT_GT(without, 1u);
  ASSERT_EQ(with.size(), 1u);
  EXPECT_EQ(with[0].votes.size(), 12u);
}

TEST(HoughClustering, MinimumVotesAndBadInput) {
  const std::vector<PoseVote> votes = ConsistentVotes(4, 1.0, 0.0, {0, 0}, 5);
  HoughOptions options;
  options.min_votes = 5;
  EXPECT_TRUE(ClusterPoseVotes(votes, kViews, options).empty());
  std::vector<PoseVote> bad = votes;
  bad[0].view = 7;
  EXPECT_THROW(ClusterPoseVotes(bad, kViews), std::invalid_argument);
  bad = votes;
  bad[1].frame_scale = 0;
  EXPECT_THROW(ClusterPoseVotes(bad, kViews), std::invalid_argument);
}

}  // namespace
}  // namespace robotd::perception
