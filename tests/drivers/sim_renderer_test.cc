// Geometric honesty of the simulated camera: what RenderView draws must be where an independent
// pinhole model (OpenCV's projectPoints) puts it, pans and parallax must shift the image as the
// geometry predicts, near things hide far things, and photographs keep their features.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/sim/camera_mount.h"
#include "drivers/sim/renderer.h"
#include "support/angles.h"
#include "tests/drivers/support/sim_test_support.h"

namespace robotd::drivers::sim {
namespace sim_renderer_test {
using ::robotd::test_support::kDeg;

using fakes::AddPoster;
using fakes::BrightCentroid;
using fakes::MarkerTexture;

// OpenCV's pinhole projection with the camera axes spelled out independently of the renderer:
// x right, y down, z along the optical axis.
cv::Point2d PinholeProject(const CameraPose& pose, const RenderOptions& options, cv::Point3d point) {
  const double yaw = pose.yaw_rad, tilt = pose.tilt_rad;
  const cv::Vec3d forward(std::cos(tilt) * std::cos(yaw), std::cos(tilt) * std::sin(yaw), std::sin(tilt));
  const cv::Vec3d right(std::sin(yaw), -std::cos(yaw), 0);
  const cv::Vec3d down = forward.cross(right);  // completes a right-handed x-right, y-down, z-forward frame
  const cv::Matx33d rotation(right[0], right[1], right[2], down[0], down[1], down[2], forward[0], forward[1], forward[2]);
  const cv::Vec3d centre(pose.position_m.x, pose.position_m.y, pose.position_m.z);
  const cv::Vec3d translation = -(rotation * centre);
  cv::Mat rvec;
  cv::Rodrigues(cv::Mat(rotation), rvec);
  const cv::Matx33d camera(options.focal_length_px, 0, (options.width_px - 1) / 2.0, 0, options.focal_length_px,
                           (options.height_px - 1) / 2.0, 0, 0, 1);
  std::vector<cv::Point2d> pixels;
  cv::projectPoints(std::vector<cv::Point3d>{point}, rvec, cv::Mat(translation), cv::Mat(camera), cv::noArray(), pixels);
  return pixels[0];
}

// A dark 20 m x 20 m room (so only the marker is bright) with one 0.4 m marker poster facing
// south, centred at (x, y, z).
World RoomWithMarker(cv::Point3d centre) {
  World world = MakeEmptyRoom(20, 20, 3);
  const int dark = world.AddTexture(MakeTexture("dark", "solid", cv::Mat(8, 8, CV_8UC3, cv::Scalar(40, 40, 40))));
  for (Panel& panel : world.panels) panel.look.texture = dark;
  world.floor.texture = world.ceiling.texture = dark;
  const int marker = world.AddTexture(MarkerTexture("marker"));
  AddPoster(world, marker, {centre.x - 0.2, centre.y}, {centre.x + 0.2, centre.y}, centre.z - 0.2, centre.z + 0.2);
  return world;
}

TEST(SimRenderer, WallPointProjectsWherePinholeModelSays) {
  const cv::Point3d marker(11.0, 19.99, 1.6);  // on the north wall
  const World world = RoomWithMarker(marker);
  const RenderOptions options;
  struct View {
    cv::Point3d position;
    double yaw_deg, tilt_deg;
  };
  for (const View& view : {View{{10, 14, 1.2}, 90, 0}, View{{10, 14, 1.2}, 80, 8}, View{{9, 12, 1.0}, 85, 14},
                           View{{12.5, 16, 2.2}, 105, -20}, View{{10.5, 10, 0.6}, 95, 10}}) {
    const CameraPose pose{view.position, view.yaw_deg * kDeg, view.tilt_deg * kDeg};
    const cv::Point2d expected = PinholeProject(pose, options, marker);
    ASSERT_GT(expected.x, 20);
    ASSERT_LT(expected.x, options.width_px - 20);
    ASSERT_GT(expected.y, 20);
    ASSERT_LT(expected.y, options.height_px - 20);
    const cv::Point2d found = BrightCentroid(RenderView(world, pose, options));
    EXPECT_NEAR(found.x, expected.x, 1.0) << "yaw " << view.yaw_deg << " tilt " << view.tilt_deg;
    EXPECT_NEAR(found.y, expected.y, 1.0) << "yaw " << view.yaw_deg << " tilt " << view.tilt_deg;
    // And the renderer's own projection agrees with OpenCV's to far below a pixel.
    cv::Point2d own;
    ASSERT_TRUE(ProjectPoint(pose, options, marker, &own));
    EXPECT_NEAR(own.x, expected.x, 1e-6);
    EXPECT_NEAR(own.y, expected.y, 1e-6);
  }
}

TEST(SimRenderer, FocalLengthAndSizeAreHonoured) {
  const cv::Point3d marker(10.6, 19.99, 1.5);
  const World world = RoomWithMarker(marker);
  RenderOptions options;
  options.width_px = 320;
  options.height_px = 240;
  options.focal_length_px = 300;
  const CameraPose pose{{10, 12, 1.2}, 90 * kDeg, 0};
  const cv::Mat image = RenderView(world, pose, options);
  EXPECT_EQ(image.cols, 320);
  EXPECT_EQ(image.rows, 240);
  EXPECT_EQ(image.type(), CV_8UC3);
  const cv::Point2d found = BrightCentroid(image);
  const cv::Point2d expected = PinholeProject(pose, options, marker);
  EXPECT_NEAR(found.x, expected.x, 1.0);
  EXPECT_NEAR(found.y, expected.y, 1.0);
}

// Sub-pixel location of `patch` in `image` near column `guess_x`, row `row`.
cv::Point2d FindPatch(const cv::Mat& image, const cv::Mat& patch, double guess_x, double row) {
  const int search = 12;
  const cv::Rect window(static_cast<int>(guess_x) - patch.cols / 2 - search, static_cast<int>(row) - patch.rows / 2 - search,
                        patch.cols + 2 * search, patch.rows + 2 * search);
  cv::Mat scores;
  cv::matchTemplate(image(window), patch, scores, cv::TM_CCOEFF_NORMED);
  cv::Point best;
  double best_score = 0;
  cv::minMaxLoc(scores, nullptr, &best_score, nullptr, &best);
  EXPECT_GT(best_score, 0.8);
  auto refine = [&](float left, float centre, float right) {
    const float denominator = left - 2 * centre + right;
    return denominator != 0 ? 0.5 * (left - right) / denominator : 0.0;
  };
  double dx = 0, dy = 0;
  if (best.x > 0 && best.x < scores.cols - 1) {
    dx = refine(scores.at<float>(best.y, best.x - 1), scores.at<float>(best.y, best.x), scores.at<float>(best.y, best.x + 1));
  }
  if (best.y > 0 && best.y < scores.rows - 1) {
    dy = refine(scores.at<float>(best.y - 1, best.x), scores.at<float>(best.y, best.x), scores.at<float>(best.y + 1, best.x));
  }
  return {window.x + best.x + dx + (patch.cols - 1) / 2.0, window.y + best.y + dy + (patch.rows - 1) / 2.0};
}

TEST(SimRenderer, PanningTenDegreesShiftsDistantTextureByThePredictedColumns) {
  // A textured wall 15 m away; the camera pans on the PTU (with its real mounting offset).
  World world = MakeEmptyRoom(30, 20, 3);
  const int blobs = world.AddTexture(
      MakeTexture("blobs", "procedural:blobs", MakeProceduralImage({ProceduralKind::kBlobs, {128, 128, 128}, 5, 512})));
  Panel wall;
  wall.from = {0, 19.99};
  wall.to = {30, 19.99};
  wall.top_m = 3;
  wall.look = {blobs, true, 2.0, 2.0, 1.0};
  world.panels.push_back(wall);
  const RenderOptions options;
  const CameraMount mount;
  const Pose2D base{15, 20 - 15 - mount.axes_m.x, 90 * kDeg};
  const cv::Mat before = RenderView(world, CameraPoseFor(base, {0, 0}, mount), options);
  const cv::Mat after = RenderView(world, CameraPoseFor(base, {10 * kDeg, 0}, mount), options);
  const double f = options.focal_length_px, cx = (options.width_px - 1) / 2.0, cy = (options.height_px - 1) / 2.0;
  const int row = static_cast<int>(cy);
  for (int u1 : {180, 250, 320}) {
    const cv::Mat patch = before(cv::Rect(u1 - 20, row - 20, 41, 41));  // centred on pixel (u1, row)
    const double azimuth = std::atan((cx - u1) / f);                     // left of the optical axis
    const double predicted = cx - f * std::tan(azimuth - 10 * kDeg);
    const cv::Point2d found = FindPatch(after, patch, predicted, row);
    EXPECT_NEAR(found.x, predicted, 1.0) << "patch at column " << u1;
    EXPECT_NEAR(found.y, row, 1.0);
  }
}

TEST(SimRenderer, OneMetreSidestepGivesThePredictedParallax) {
  const RenderOptions options;
  const double f = options.focal_length_px, cx = (options.width_px - 1) / 2.0, cy = (options.height_px - 1) / 2.0;
  const cv::Point3d near_marker(9.5, 8.0, 1.0), far_marker(10.8, 16.0, 1.5);
  for (const cv::Point3d& marker : {near_marker, far_marker}) {
    const World world = RoomWithMarker(marker);
    const CameraPose left{{10, 4, 1.2}, 90 * kDeg, 0}, right{{11, 4, 1.2}, 90 * kDeg, 0};
    const cv::Point2d seen_left = BrightCentroid(RenderView(world, left, options));
    const cv::Point2d seen_right = BrightCentroid(RenderView(world, right, options));
    const double depth = marker.y - 4;
    // Facing +y, image x grows towards +x: u = cx + f (X - x_camera) / Z, v = cy - f (z - z_camera) / Z.
    EXPECT_NEAR(seen_left.x, cx + f * (marker.x - 10) / depth, 1.0);
    EXPECT_NEAR(seen_right.x, cx + f * (marker.x - 11) / depth, 1.0);
    EXPECT_NEAR(seen_left.x - seen_right.x, f / depth, 1.0) << "depth " << depth;
    EXPECT_NEAR(seen_left.y, cy - f * (marker.z - 1.2) / depth, 1.0);
  }
}

TEST(SimRenderer, NearSurfacesHideFarOnes) {
  const cv::Point3d marker(10.0, 19.99, 1.2);
  World world = RoomWithMarker(marker);
  const CameraPose pose{{10, 14, 1.2}, 90 * kDeg, 0};
  const RenderOptions options;
  EXPECT_GT(BrightCentroid(RenderView(world, pose, options)).x, 0);
  // A dark free-standing panel between the camera and the marker hides it.
  const int dark = world.AddTexture(MakeTexture("dark", "solid", cv::Mat(8, 8, CV_8UC3, cv::Scalar(30, 30, 30))));
  AddPoster(world, dark, {9.5, 17}, {10.5, 17}, 0.5, 2.0);
  EXPECT_LT(BrightCentroid(RenderView(world, pose, options)).x, 0);
  // Lowered below the line of sight, it no longer does.
  world.panels.back().top_m = 0.9;
  EXPECT_GT(BrightCentroid(RenderView(world, pose, options)).x, 0);
}

TEST(SimRenderer, FloorBelowAndCeilingAboveTheHorizon) {
  World world = MakeEmptyRoom(40, 40, 2.5);
  const int red = world.AddTexture(MakeTexture("red", "solid", cv::Mat(8, 8, CV_8UC3, cv::Scalar(0, 0, 200))));
  const int blue = world.AddTexture(MakeTexture("blue", "solid", cv::Mat(8, 8, CV_8UC3, cv::Scalar(200, 0, 0))));
  world.floor.texture = red;
  world.ceiling.texture = blue;
  const cv::Mat image = RenderView(world, {{20, 20, 1.2}, 0.3, 0}, RenderOptions{});
  const cv::Vec3b bottom = image.at<cv::Vec3b>(image.rows - 1, image.cols / 2);
  const cv::Vec3b top = image.at<cv::Vec3b>(0, image.cols / 2);
  EXPECT_GT(bottom[2], 100);
  EXPECT_LT(bottom[0], 20);
  EXPECT_GT(top[0], 100);
  EXPECT_LT(top[2], 20);
}

TEST(SimRenderer, LightingAndBrightnessScaleThePicture) {
  const World world = MakeEmptyRoom(6, 6, 2.5);
  const CameraPose pose{{3, 3, 1.2}, 0.5, 0};
  RenderOptions options;
  const double normal = cv::mean(RenderView(world, pose, options))[0];
  options.brightness = 0.5;
  const double half = cv::mean(RenderView(world, pose, options))[0];
  EXPECT_NEAR(half, normal / 2, normal * 0.03);
  options.brightness = 1;
  Lighting dim = world.lighting;
  dim.ambient /= 2;
  dim.key /= 2;
  options.lighting = dim;
  EXPECT_NEAR(cv::mean(RenderView(world, pose, options))[0], normal / 2, normal * 0.03);
}

TEST(SimRenderer, BackOfAOneSidedPosterIsPlain) {
  const cv::Point3d marker(10.0, 15, 1.2);
  const World world = RoomWithMarker(marker);
  const RenderOptions options;
  // From behind (north of it, looking south) the marker does not show.
  const cv::Mat behind = RenderView(world, {{10, 18, 1.2}, -90 * kDeg, 0}, options);
  EXPECT_LT(BrightCentroid(behind).x, 0);
  cv::Mat grey;
  cv::cvtColor(behind(cv::Rect(300, 220, 40, 40)), grey, cv::COLOR_BGR2GRAY);
  cv::Scalar mean, stddev;
  cv::meanStdDev(grey, mean, stddev);
  EXPECT_LT(stddev[0], 1.0);
}

TEST(SimRenderer, RejectsBadOptionsAndSteepViews) {
  const World world = MakeEmptyRoom(4, 4, 2.5);
  RenderOptions options;
  options.width_px = 4;
  EXPECT_THROW(RenderView(world, {{2, 2, 1}, 0, 0}, options), std::invalid_argument);
  options = {};
  options.focal_length_px = 0;
  EXPECT_THROW(RenderView(world, {{2, 2, 1}, 0, 0}, options), std::invalid_argument);
  EXPECT_THROW(RenderView(world, {{2, 2, 1}, 0, 80 * kDeg}, RenderOptions{}), std::invalid_argument);
  EXPECT_NO_THROW(RenderView(world, {{2, 2, 1}, 0, 47 * kDeg}, RenderOptions{}));
}

TEST(SimRenderer, DistanceAlongRayHitsTheNearestSurface) {
  const World world = MakeEmptyRoom(4, 6, 2.5);
  EXPECT_NEAR(DistanceAlongRay(world, {1, 2, 1.0}, {1, 0, 0}), 3.0, 1e-9);
  EXPECT_NEAR(DistanceAlongRay(world, {1, 2, 1.0}, {0, 0, -1}), 1.0, 1e-9);
  EXPECT_NEAR(DistanceAlongRay(world, {1, 2, 1.0}, {0, 0, 2}), 1.5, 1e-9);
  EXPECT_NEAR(DistanceAlongRay(world, {1, 2, 1.0}, {0, 1, 0}), 4.0, 1e-9);
}

TEST(SimRenderer, SiftFindsAsManyFeaturesInARenderedPhotoAsInThePhoto) {
  const std::filesystem::path photo_path = std::filesystem::path(ROBOTD_OPENCV_DATA_DIR) / "graf1.png";
  const cv::Mat photo = cv::imread(photo_path.string(), cv::IMREAD_COLOR);
  if (photo.empty()) GTEST_SKIP() << photo_path << " not installed (Debian package opencv-doc)";
  World world = MakeEmptyRoom(20, 20, 3);
  const int texture = world.AddTexture(MakeTexture("graffiti", photo_path.string(), photo));
  // A 2 m wide print of the photo, seen square-on from where it spans 560 px.
  const RenderOptions options;
  const double width_m = 2.0, height_m = width_m * photo.rows / photo.cols;
  const double width_px = 560, height_px = width_px * photo.rows / photo.cols;
  const double distance = options.focal_length_px * width_m / width_px;
  AddPoster(world, texture, {9, 19.99}, {11, 19.99}, 1.2 - height_m / 2, 1.2 + height_m / 2);
  const cv::Mat rendered = RenderView(world, {{10, 19.99 - distance, 1.2}, 90 * kDeg, 0}, options);
  const cv::Rect poster(static_cast<int>(std::round((options.width_px - width_px) / 2)) + 2,
                        static_cast<int>(std::round((options.height_px - height_px) / 2)) + 2,
                        static_cast<int>(width_px) - 4, static_cast<int>(height_px) - 4);
  cv::Mat source;
  cv::resize(photo, source, cv::Size(static_cast<int>(width_px), static_cast<int>(height_px)), 0, 0, cv::INTER_AREA);
  source = source(cv::Rect(2, 2, poster.width, poster.height));

  const cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  std::vector<cv::KeyPoint> rendered_points, source_points;
  cv::Mat rendered_descriptors, source_descriptors;
  sift->detectAndCompute(rendered(poster), cv::noArray(), rendered_points, rendered_descriptors);
  sift->detectAndCompute(source, cv::noArray(), source_points, source_descriptors);
  ASSERT_GT(source_points.size(), 300u);
  const double ratio = static_cast<double>(rendered_points.size()) / source_points.size();
  EXPECT_GT(ratio, 0.75) << rendered_points.size() << " vs " << source_points.size();
  EXPECT_LT(ratio, 1.33) << rendered_points.size() << " vs " << source_points.size();

  // The features are the photo's own: most rendered ones match a source feature (Lowe's ratio
  // test) at the same place.
  cv::BFMatcher matcher(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> matches;
  matcher.knnMatch(rendered_descriptors, source_descriptors, matches, 2);
  int good = 0;
  for (const auto& pair : matches) {
    if (pair.size() < 2 || pair[0].distance > 0.8 * pair[1].distance) continue;
    const cv::Point2f a = rendered_points[pair[0].queryIdx].pt, b = source_points[pair[0].trainIdx].pt;
    if (cv::norm(a - b) < 2.0) ++good;
  }
  EXPECT_GT(good, static_cast<int>(rendered_points.size() / 2)) << good << " of " << rendered_points.size();
}

}  // namespace sim_renderer_test
}  // namespace robotd::drivers::sim
