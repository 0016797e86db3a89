#pragma once
// Planar scenes with a known model -> frame homography, for measuring how well a recognizer's
// outline fits (issue 18): the Oxford graffiti pair that opencv-doc ships (graf1.png, graf3.png
// and H1to3p.xml: a real photograph from another viewpoint, about 40-50 degrees apart), and
// synthetic views of real photos as a pinhole camera sees a poster slanted by a yaw and a pitch.
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <vector>

namespace robotd::perception {

struct GraffitiPair {
  cv::Mat graf1, graf3;  // BGR, 800x640
  cv::Matx33d graf1_to_graf3;
};
// Reads the pair from `data_dir` (e.g. /usr/share/doc/opencv-doc/examples/data); nullopt when a
// file is missing or unreadable.
std::optional<GraffitiPair> LoadGraffitiPair(const std::filesystem::path& data_dir);

struct SlantedView {
  double yaw_rad = 0;            // poster turned about its vertical axis (0 = facing the camera)
  double pitch_rad = 0;          // about its horizontal axis
  double roll_rad = 0;           // about the optical axis
  double width_px = 300;         // projected width of the poster when facing the camera, pixels
  cv::Point2d center_px;         // where the poster's centre appears in the frame
  double focal_length_px = 525;  // a 640x480 camera with a ~63 degree horizontal field of view
};

// Model image pixels -> frame pixels of a poster showing the whole `model_size` image, seen by a
// pinhole camera (H = K [r1 r2 t], Hartley & Zisserman eq. 8.1 for the plane Z = 0).
cv::Matx33d SlantedPosterHomography(cv::Size model_size, const SlantedView& view);

// Warps `model` by `homography` (model -> frame) onto `frame`, the rest of `frame` as is.
void PastePerspective(cv::Mat& frame, const cv::Mat& model, const cv::Matx33d& homography);

// Distances between `estimated` corners (frame pixels) and `model_corners` mapped by `truth`.
std::vector<double> CornerErrorsPx(std::span<const cv::Point2d> estimated, const cv::Matx33d& truth,
                                   std::span<const cv::Point2f> model_corners);
// `model_corners` mapped by `homography` (points at infinity are skipped).
std::vector<cv::Point2d> ProjectCorners(const cv::Matx33d& homography,
                                        std::span<const cv::Point2f> model_corners);

}  // namespace robotd::perception
