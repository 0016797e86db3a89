// DoG with and without the doubled first octave (DogOptions::first_octave_scale, issue 15): the
// same blobs, repeatable under rotation and scaling, matchable descriptors, option errors.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "perception/features/detect_features.h"
#include "perception/matching/descriptor_matching.h"
#include "perception/support/features_test_images.h"

namespace robotd::perception {
namespace features_dog_detector_test {

FeatureOptions WithFirstOctaveScale(double scale) {
  FeatureOptions options;
  options.dog.first_octave_scale = scale;
  return options;
}

struct Blob {
  cv::Point2f centre;
  double sigma_px;
};

// Dark Gaussian blobs on a grey background, slightly blurred as a camera would.
cv::Mat BlobImage(const std::vector<Blob>& blobs) {
  cv::Mat image(240, 320, CV_32F, cv::Scalar(200));
  for (const Blob& blob : blobs) {
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        const double dx = x - blob.centre.x, dy = y - blob.centre.y;
        image.at<float>(y, x) -=
            static_cast<float>(150 * std::exp(-(dx * dx + dy * dy) / (2 * blob.sigma_px * blob.sigma_px)));
      }
    }
  }
  cv::Mat gray;
  image.convertTo(gray, CV_8U);
  return gray;
}

// The feature nearest to `point`; nullptr for an empty set.
const Feature* Nearest(const FeatureSet& set, cv::Point2f point) {
  const Feature* best = nullptr;
  double best_d2 = 1e30;
  for (const Feature& f : set.features) {
    const cv::Point2f d = f.position - point;
    if (d.dot(d) < best_d2) {
      best_d2 = d.dot(d);
      best = &f;
    }
  }
  return best;
}

cv::Point2f Apply(const cv::Matx33d& h, cv::Point2f p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1);
  return {static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2])};
}

// Share of the features of `a` that land inside `b`'s image under `h` and have a feature of `b`
// within `tolerance_px` whose scale agrees within a factor 1.5 (scale-corrected by `scale`).
double Repeatability(const FeatureSet& a, const FeatureSet& b, const cv::Matx33d& h, double scale,
                     cv::Size size, double tolerance_px) {
  int visible = 0, repeated = 0;
  for (const Feature& f : a.features) {
    const cv::Point2f p = Apply(h, f.position);
    if (p.x < 8 || p.y < 8 || p.x > size.width - 9 || p.y > size.height - 9) continue;
    ++visible;
    for (const Feature& g : b.features) {
      const cv::Point2f d = g.position - p;
      const double ratio = g.scale / (f.scale * scale);
      if (d.dot(d) <= tolerance_px * tolerance_px && ratio > 1 / 1.5 && ratio < 1.5) {
        ++repeated;
        break;
      }
    }
  }
  return visible ? static_cast<double>(repeated) / visible : 0;
}

TEST(DogDetector, FindsTheSameBlobsWithAndWithoutTheDoubledOctave) {
  const std::vector<Blob> blobs = {
      {{60, 60}, 3}, {{160, 70}, 4.5}, {{250, 80}, 6}, {{80, 170}, 8}, {{200, 170}, 10}};
  const cv::Mat image = BlobImage(blobs);
  const FeatureSet doubled = DetectFeatures(image, "D", WithFirstOctaveScale(2));
  const FeatureSet single = DetectFeatures(image, "D", WithFirstOctaveScale(1));
  const FeatureSet between = DetectFeatures(image, "D", WithFirstOctaveScale(1.5));
  for (const Blob& blob : blobs) {
    // OpenCV's doubled octave reports positions 0.25 px right of and below the truth (resize's
    // pixel-centre convention; kept in the old path); the reduced path removes that offset.
    for (const auto& [set, tolerance_px] : {std::pair{&doubled, 0.5}, {&single, 0.2}, {&between, 0.2}}) {
      const Feature* f = Nearest(*set, blob.centre);
      ASSERT_NE(f, nullptr);
      EXPECT_LT(cv::norm(f->position - blob.centre), tolerance_px) << "blob sigma " << blob.sigma_px;
      // A Gaussian blob of sigma s peaks in the scale-normalized DoG at sigma ~ s.
      EXPECT_NEAR(f->scale / blob.sigma_px, 1.0, 0.15) << "blob sigma " << blob.sigma_px;
    }
    const Feature* a = Nearest(doubled, blob.centre);
    const Feature* b = Nearest(single, blob.centre);
    EXPECT_LT(cv::norm(a->position - b->position), 0.4) << "blob sigma " << blob.sigma_px;
    EXPECT_NEAR(b->scale / a->scale, 1.0, 0.1) << "blob sigma " << blob.sigma_px;
  }
}

TEST(DogDetector, WithoutTheDoubledOctaveIsRepeatableUnderRotationAndScaling) {
  const cv::Mat photo = test_support::PhotoCrop("graf1.png", {320, 240});
  ASSERT_FALSE(photo.empty()) << "opencv-doc photos missing in " << ROBOTD_OPENCV_DATA_DIR;
  const double scale = 0.8;
  const cv::Matx33d h = test_support::TestHomography(photo.size(), 0.5, scale, 0);
  const cv::Mat warped = test_support::Warp(photo, h);
  std::vector<double> repeatability;
  for (double first_octave_scale : {2.0, 1.0}) {
    const FeatureOptions options = WithFirstOctaveScale(first_octave_scale);
    const FeatureSet a = DetectFeatures(photo, "D", options);
    const FeatureSet b = DetectFeatures(warped, "D", options);
    ASSERT_GE(a.size(), 100u);
    repeatability.push_back(Repeatability(a, b, h, scale, warped.size(), 2.0));
    EXPECT_GE(repeatability.back(), 0.5) << "first_octave_scale " << first_octave_scale;
  }
  EXPECT_GE(repeatability[1], repeatability[0] - 0.1);
}

TEST(DogDetector, DescriptorsMatchAcrossARotationWithoutTheDoubledOctave) {
  const cv::Mat photo = test_support::PhotoCrop("graf1.png", {320, 240});
  ASSERT_FALSE(photo.empty());
  const cv::Matx33d h = test_support::TestHomography(photo.size(), 0.7, 1.0, 0);
  const cv::Mat rotated = test_support::Warp(photo, h);
  const FeatureOptions options = WithFirstOctaveScale(1);
  const FeatureSet a = DetectFeatures(photo, "D", options);
  const FeatureSet b = DetectFeatures(rotated, "D", options);
  const std::vector<FeatureMatch> matches = MatchDescriptors(a.descriptors, b.descriptors);
  ASSERT_GE(matches.size(), 100u);
  int correct = 0;
  for (const FeatureMatch& match : matches) {
    const cv::Point2f expected = Apply(h, a.features[match.query].position);
    if (cv::norm(expected - b.features[match.train].position) < 2.0) ++correct;
  }
  EXPECT_GE(static_cast<double>(correct) / matches.size(), 0.9);
}

TEST(DogDetector, WithoutTheDoubledOctaveKeepsTheLargerRegionsOnly) {
  const cv::Mat photo = test_support::PhotoCrop("graf1.png", {320, 240});
  ASSERT_FALSE(photo.empty());
  const FeatureSet doubled = DetectFeatures(photo, "D", WithFirstOctaveScale(2));
  const FeatureSet single = DetectFeatures(photo, "D", WithFirstOctaveScale(1));
  EXPECT_LT(single.size(), doubled.size());
  // The smallest detection sigma is sigma 1.6 at the first octave's sampling (Lowe 2004 sec. 3.3).
  for (const Feature& f : single.features) EXPECT_GT(f.scale, 1.5);
  EXPECT_EQ(single.descriptors.rows, static_cast<int>(single.size()));
}

TEST(DogDetector, WorksOnTheSmallestImages) {
  const cv::Mat tiny = test_support::PhotoCrop("graf1.png", {16, 16});
  ASSERT_FALSE(tiny.empty());
  for (double scale : {1.0, 1.5, 2.0}) {
    const FeatureSet set = DetectFeatures(tiny, "D", WithFirstOctaveScale(scale));
    EXPECT_EQ(set.descriptors.rows, static_cast<int>(set.size()));
  }
}

TEST(DogDetector, RejectsAFirstOctaveScaleOutsideOneToTwo) {
  for (double scale : {0.5, 2.5}) {
    try {
      DetectFeatures(test_support::FlatImage({64, 64}), "D", WithFirstOctaveScale(scale));
      ADD_FAILURE() << "accepted first_octave_scale " << scale;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("DogOptions.first_octave_scale"), std::string::npos)
          << error.what();
    }
  }
  DogOptions options;
  options.sigma = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

}  // namespace features_dog_detector_test
}  // namespace robotd::perception
