#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "perception/evaluation/detections_json.h"
#include "support/error_of.h"

namespace robotd::perception {
namespace detections_json_test {

Detection Sample() {
  Detection d;
  d.object = "poster";
  d.box = cv::Rect2d(10.5, 20, 100, 80);
  d.outline = {{10.5, 20}, {110.5, 22}, {108, 100}, {12, 98}};
  d.affine = cv::Matx23d(0.5, 0.1, 10, -0.1, 0.5, 20);
  d.has_affine = true;
  d.homography = cv::Matx33d(0.5, 0.1, 10, -0.1, 0.5, 20, 1e-4, 2e-5, 1);
  d.pose_model = PoseModel::kHomography;
  d.inliers = 42;
  d.score = 42;
  d.frame_sequence = 7;
  return d;
}

TEST(DetectionsJson, RoundTripsEveryField) {
  const Detection d = Sample();
  const nlohmann::json j = DetectionToJson(d);
  EXPECT_EQ(j.at("pose_model"), "homography");
  EXPECT_EQ(j.at("box").size(), 4u);
  EXPECT_EQ(j.at("outline").size(), 4u);
  const Detection back = DetectionFromJson(nlohmann::json::parse(j.dump()));
  EXPECT_EQ(back.object, d.object);
  EXPECT_EQ(back.box, d.box);
  EXPECT_EQ(back.outline, d.outline);
  EXPECT_EQ(back.pose_model, PoseModel::kHomography);
  EXPECT_TRUE(back.has_affine);
  EXPECT_EQ(back.affine, d.affine);
  EXPECT_EQ(back.homography, d.homography);
  EXPECT_EQ(back.inliers, 42);
  EXPECT_EQ(back.frame_sequence, 7u);
}

TEST(DetectionsJson, AnAffineDetectionHasNoHomography) {
  Detection d = Sample();
  d.pose_model = PoseModel::kAffine;
  const nlohmann::json j = DetectionToJson(d);
  EXPECT_TRUE(j.at("homography").is_null());
  EXPECT_EQ(j.at("pose_model"), "affine");
}

TEST(DetectionsJson, TheFileListsFramesAndMalformedDetectionsNameTheField) {
  const std::vector<FrameDetections> frames{{0, "frames/000000.png", 3, {Sample()}},
                                            {1, "frames/000001.png", 4, {}}};
  const nlohmann::json file = nlohmann::json::parse(FormatDetectionsFile("sift:default", "seq.json", frames));
  EXPECT_EQ(file.at("format"), "robotd-detections");
  EXPECT_EQ(file.at("format_version"), kDetectionsFormatVersion);
  ASSERT_EQ(file.at("frames").size(), 2u);
  EXPECT_EQ(file.at("frames")[0].at("detections")[0].at("object"), "poster");
  EXPECT_TRUE(file.at("frames")[1].at("detections").empty());
  nlohmann::json broken = DetectionToJson(Sample());
  broken["box"] = {1, 2, 3};
  EXPECT_THAT(test_support::ErrorOf<std::invalid_argument>([&] { DetectionFromJson(broken); }),
              ::testing::HasSubstr("detection.box"));
  broken = DetectionToJson(Sample());
  broken["pose_model"] = "cubic";
  EXPECT_THROW(DetectionFromJson(broken), std::invalid_argument);
}

}  // namespace detections_json_test
}  // namespace robotd::perception
