#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/binary_format.h"
#include "perception/sift_recognition/object_database.h"
#include "perception/support/sift_recognition_scenes.h"
#include "support/temp_dir.h"

namespace robotd::perception {
namespace {

TEST(SiftObjectDatabase, AddsListsAndRemovesObjects) {
  const cv::Mat photo = test_support::ModelPhoto("box.png", 200);
  if (photo.empty()) GTEST_SKIP() << "opencv-doc photos missing";
  SiftObjectDatabase database("DoG");
  EXPECT_EQ(database.detectors(), "D");
  const ObjectModel& added = database.AddObject("box", {ModelImage{photo, {}, {}}});
  ASSERT_EQ(added.views.size(), 1u);
  EXPECT_GT(added.views[0].features.size(), 20u);
  EXPECT_EQ(added.views[0].image_size, photo.size());
  database.AddObject("box_part", {ModelImage{photo, {}, cv::Rect(10, 10, 80, 60)}});
  EXPECT_EQ(database.ObjectNames(), (std::vector<std::string>{"box", "box_part"}));
  EXPECT_THROW(database.AddObject("box", {ModelImage{photo, {}, {}}}), std::invalid_argument);
  EXPECT_THROW(database.AddObject("", {ModelImage{photo, {}, {}}}), std::invalid_argument);
  EXPECT_THROW(database.AddObject("x", {ModelImage{photo, {}, cv::Rect(-5, 0, 10, 10)}}),
               std::invalid_argument);
  const uint64_t revision = database.revision();
  EXPECT_TRUE(database.RemoveObject("box"));
  EXPECT_FALSE(database.RemoveObject("box"));
  EXPECT_NE(database.revision(), revision);
  EXPECT_EQ(database.ObjectNames(), (std::vector<std::string>{"box_part"}));
}

TEST(SiftObjectDatabase, KeepsOnlyFeaturesInsideTheBoxOrMask) {
  const cv::Mat photo = test_support::ModelPhoto("graf1.png", 200);
  if (photo.empty()) GTEST_SKIP() << "opencv-doc photos missing";
  const cv::Rect box(40, 30, 90, 70);
  const ObjectView boxed = MakeObjectView(ModelImage{photo, {}, box}, "D", {});
  ASSERT_FALSE(boxed.features.empty());
  for (const Feature& f : boxed.features.features)
    EXPECT_TRUE(box.contains(cv::Point(cvRound(f.position.x), cvRound(f.position.y))));
  EXPECT_EQ(boxed.outline.front(), cv::Point2f(40, 30));
  cv::Mat mask = cv::Mat::zeros(photo.size(), CV_8U);
  cv::circle(mask, {100, 70}, 40, 255, -1);
  const ObjectView masked = MakeObjectView(ModelImage{photo, mask, {}}, "D", {});
  ASSERT_FALSE(masked.features.empty());
  for (const Feature& f : masked.features.features)
    EXPECT_LE(cv::norm(f.position - cv::Point2f(100, 70)), 41.5);
  const ObjectView whole = MakeObjectView(ModelImage{photo, {}, {}}, "D", {});
  EXPECT_GT(whole.features.size(), masked.features.size());
  EXPECT_THROW(MakeObjectView(ModelImage{photo, cv::Mat::zeros(photo.size(), CV_8U), {}}, "D", {}),
               std::invalid_argument);
}

TEST(SiftObjectDatabase, RoundTripsThroughItsFileAndRejectsACorruptOne) {
  const cv::Mat photo = test_support::ModelPhoto("box.png", 160);
  if (photo.empty()) GTEST_SKIP() << "opencv-doc photos missing";
  SiftObjectDatabase database("D");
  database.AddObject("box", {ModelImage{photo, {}, {}}, ModelImage{photo, {}, cv::Rect(0, 0, 100, 80)}});
  test_support::TempDir dir;
  const auto file = dir / "objects.rdb";
  database.Save(file);
  const SiftObjectDatabase loaded = SiftObjectDatabase::Load(file);
  EXPECT_EQ(loaded.detectors(), "D");
  ASSERT_EQ(loaded.ObjectNames(), database.ObjectNames());
  const ObjectModel& a = database.objects()[0];
  const ObjectModel& b = loaded.objects()[0];
  ASSERT_EQ(b.views.size(), 2u);
  for (size_t v = 0; v < 2; ++v) {
    EXPECT_EQ(b.views[v].image_size, a.views[v].image_size);
    EXPECT_EQ(b.views[v].outline, a.views[v].outline);
    ASSERT_EQ(b.views[v].features.size(), a.views[v].features.size());
    EXPECT_EQ(cv::norm(b.views[v].features.descriptors, a.views[v].features.descriptors, cv::NORM_INF), 0);
    for (size_t i = 0; i < a.views[v].features.size(); ++i) {
      EXPECT_EQ(b.views[v].features.features[i].position, a.views[v].features.features[i].position);
      EXPECT_EQ(b.views[v].features.features[i].scale, a.views[v].features.features[i].scale);
      EXPECT_EQ(b.views[v].features.features[i].orientation_rad,
                a.views[v].features.features[i].orientation_rad);
    }
  }

  std::string bytes = ReadWholeFile(file);
  bytes[bytes.size() / 2] ^= 0x5a;
  WriteFileAtomically(dir / "corrupt.rdb", bytes);
  EXPECT_THROW(SiftObjectDatabase::Load(dir / "corrupt.rdb"), FileError);
  WriteFileAtomically(dir / "truncated.rdb", ReadWholeFile(file).substr(0, 100));
  EXPECT_THROW(SiftObjectDatabase::Load(dir / "truncated.rdb"), FileError);
  EXPECT_THROW(SiftObjectDatabase::Load(dir / "missing.rdb"), FileError);
}

TEST(SiftObjectDatabase, StoresTheFeatureOptionsItWasBuiltWith) {
  const cv::Mat photo = test_support::ModelPhoto("box.png", 200);
  if (photo.empty()) GTEST_SKIP() << "opencv-doc photos missing";
  FeatureOptions options;
  options.max_features_per_detector = 50;
  options.dog.contrast_threshold = 0.03;
  options.covariant.first_octave = -1;
  options.descriptor.clip_threshold = 0.25f;
  SiftObjectDatabase database("D", options);
  database.AddObject("box", {ModelImage{photo, {}, {}}});
  EXPECT_LE(database.FeatureCount(), 50u);
  test_support::TempDir dir;
  database.Save(dir / "objects.rdb");
  const SiftObjectDatabase loaded = SiftObjectDatabase::Load(dir / "objects.rdb");
  EXPECT_EQ(loaded.feature_options().max_features_per_detector, 50);
  EXPECT_EQ(loaded.feature_options().dog.contrast_threshold, 0.03);
  EXPECT_EQ(loaded.feature_options().covariant.first_octave, -1);
  EXPECT_EQ(loaded.feature_options().descriptor.clip_threshold, 0.25f);
  EXPECT_EQ(loaded.feature_options().mser.delta, FeatureOptions{}.mser.delta);

  // Recorded since format 3 (issue 15): frames are described at the models' first octave.
  FeatureOptions single;
  single.dog.first_octave_scale = 1;
  SiftObjectDatabase at_one("D", single);
  at_one.AddObject("box", {ModelImage{photo, {}, {}}});
  at_one.Save(dir / "single.rdb");
  EXPECT_EQ(SiftObjectDatabase::Load(dir / "single.rdb").feature_options().dog.first_octave_scale, 1);
  EXPECT_EQ(loaded.feature_options().dog.first_octave_scale, FeatureOptions{}.dog.first_octave_scale);

  FeatureOptions bad;
  bad.dog.sigma = -1;
  EXPECT_THROW(SiftObjectDatabase("D", bad), std::invalid_argument);
}

TEST(SiftObjectDatabase, ReadsVersionOneFilesWithDefaultOptions) {
  // A version-1 payload: detector combination, then the objects (none here).
  BinaryWriter writer;
  writer.PutString("D");
  writer.Put<uint64_t>(0);
  test_support::TempDir dir;
  WriteContainer(dir / "v1.rdb", "RDSIFTDB", 1, writer.bytes());
  const SiftObjectDatabase loaded = SiftObjectDatabase::Load(dir / "v1.rdb");
  EXPECT_EQ(loaded.detectors(), "D");
  EXPECT_TRUE(loaded.objects().empty());
  EXPECT_EQ(loaded.feature_options().max_features_per_detector, 0);
  EXPECT_EQ(loaded.feature_options().dog.first_octave_scale, 2);  // what files before format 3 used
  WriteContainer(dir / "v9.rdb", "RDSIFTDB", 9, writer.bytes());
  EXPECT_THROW(SiftObjectDatabase::Load(dir / "v9.rdb"), FileError);
}

}  // namespace
}  // namespace robotd::perception
