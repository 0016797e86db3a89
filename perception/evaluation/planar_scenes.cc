#include "perception/evaluation/planar_scenes.h"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace robotd::perception {

std::optional<GraffitiPair> LoadGraffitiPair(const std::filesystem::path& data_dir) {
  GraffitiPair pair;
  pair.graf1 = cv::imread((data_dir / "graf1.png").string(), cv::IMREAD_COLOR);
  pair.graf3 = cv::imread((data_dir / "graf3.png").string(), cv::IMREAD_COLOR);
  const std::filesystem::path h_file = data_dir / "H1to3p.xml";
  if (pair.graf1.empty() || pair.graf3.empty() || !std::filesystem::exists(h_file)) return std::nullopt;
  cv::FileStorage storage(h_file.string(), cv::FileStorage::READ);
  cv::Mat h;
  storage.getFirstTopLevelNode() >> h;
  if (h.rows != 3 || h.cols != 3) return std::nullopt;
  h.convertTo(h, CV_64F);
  pair.graf1_to_graf3 = cv::Matx33d(h.ptr<double>());
  pair.graf1_to_graf3 *= 1.0 / pair.graf1_to_graf3(2, 2);
  return pair;
}

cv::Matx33d SlantedPosterHomography(cv::Size model_size, const SlantedView& view) {
  const double cx = model_size.width / 2.0, cy = model_size.height / 2.0;
  // The poster is model_size.width units wide; at this distance it projects to width_px.
  const double distance = view.focal_length_px * model_size.width / view.width_px;
  const double cp = std::cos(view.pitch_rad), sp = std::sin(view.pitch_rad);
  const double cyaw = std::cos(view.yaw_rad), syaw = std::sin(view.yaw_rad);
  const double cr = std::cos(view.roll_rad), sr = std::sin(view.roll_rad);
  const cv::Matx33d rx(1, 0, 0, 0, cp, -sp, 0, sp, cp);
  const cv::Matx33d ry(cyaw, 0, syaw, 0, 1, 0, -syaw, 0, cyaw);
  const cv::Matx33d rz(cr, -sr, 0, sr, cr, 0, 0, 0, 1);
  const cv::Matx33d r = rz * ry * rx;
  const cv::Matx33d k(view.focal_length_px, 0, view.center_px.x, 0, view.focal_length_px, view.center_px.y, 0,
                      0, 1);
  const cv::Matx33d plane(r(0, 0), r(0, 1), 0, r(1, 0), r(1, 1), 0, r(2, 0), r(2, 1), distance);
  const cv::Matx33d centre(1, 0, -cx, 0, 1, -cy, 0, 0, 1);
  cv::Matx33d h = k * plane * centre;
  return h * (1.0 / h(2, 2));
}

void PastePerspective(cv::Mat& frame, const cv::Mat& model, const cv::Matx33d& homography) {
  cv::Mat warped, mask;
  cv::warpPerspective(model, warped, cv::Mat(homography), frame.size(), cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT);
  cv::warpPerspective(cv::Mat(model.size(), CV_8U, cv::Scalar(255)), mask, cv::Mat(homography), frame.size(),
                      cv::INTER_NEAREST, cv::BORDER_CONSTANT);
  warped.copyTo(frame, mask);
}

std::vector<cv::Point2d> ProjectCorners(const cv::Matx33d& h, std::span<const cv::Point2f> corners) {
  std::vector<cv::Point2d> projected;
  for (const cv::Point2f& c : corners) {
    const double w = h(2, 0) * c.x + h(2, 1) * c.y + h(2, 2);
    if (!(std::abs(w) > 1e-12)) continue;
    projected.emplace_back((h(0, 0) * c.x + h(0, 1) * c.y + h(0, 2)) / w,
                           (h(1, 0) * c.x + h(1, 1) * c.y + h(1, 2)) / w);
  }
  return projected;
}

std::vector<double> CornerErrorsPx(std::span<const cv::Point2d> estimated, const cv::Matx33d& truth,
                                   std::span<const cv::Point2f> model_corners) {
  const std::vector<cv::Point2d> expected = ProjectCorners(truth, model_corners);
  std::vector<double> errors;
  for (size_t i = 0; i < std::min(estimated.size(), expected.size()); ++i)
    errors.push_back(cv::norm(estimated[i] - expected[i]));
  return errors;
}

}  // namespace robotd::perception
