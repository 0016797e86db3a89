#include "navigation/planar_essential.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "navigation/place_signature.h"

namespace robotd::navigation {

namespace planar_essential {

cv::Vec3d Unit(const cv::Vec3d& v) {
  const double n = cv::norm(v);
  return n > 0 ? v / n : v;
}

bool Finite(const cv::Vec3d& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

cv::Matx33d RotationAboutVertical(double yaw_rad) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  return {c, 0, s, 0, 1, 0, -s, 0, c};
}

// Depths (along the reference ray, along the query ray) of the point closest to both rays of
// lambda_r p_r = lambda_q R p_q + t; false for (nearly) parallel rays.
bool Triangulate(const cv::Matx33d& rotation, const cv::Vec3d& translation, const BearingCorrespondence& c,
                 double* depth_reference, double* depth_query) {
  const cv::Vec3d a = Unit(c.reference);
  const cv::Vec3d b = rotation * Unit(c.query);
  const double ab = a.dot(b);
  const double det = 1 - ab * ab;
  if (det < 1e-10) return false;
  const double at = a.dot(translation), bt = b.dot(translation);
  // [1, -ab; -ab, 1] [lr; lq] = [at; -bt]
  *depth_reference = (at - ab * bt) / det;
  *depth_query = (ab * at - bt) / det;
  return true;
}

// Correspondences that triangulate in front of both cameras for (R, t), and those in front for
// (R, -t) (both depths negative for (R, t)).
struct SideCounts {
  int front = 0, behind = 0;
};
SideCounts CountSides(const cv::Matx33d& rotation, const cv::Vec3d& translation,
                      std::span<const BearingCorrespondence> correspondences) {
  SideCounts counts;
  for (const auto& c : correspondences) {
    double lr = 0, lq = 0;
    if (!Triangulate(rotation, translation, c, &lr, &lq)) continue;
    if (lr > 0 && lq > 0) ++counts.front;
    if (lr < 0 && lq < 0) ++counts.behind;
  }
  return counts;
}

// For planar motion both cameras are at the same height, so a point above (below) one horizon is
// above (below) the other: a correspondence whose elevations differ in sign cannot be an inlier.
// This matters because points near the horizon satisfy eq. 3.4 for every E (each row has a y).
std::vector<int> Inliers(EssentialSolver solver, const cv::Matx33d& essential,
                         std::span<const BearingCorrespondence> correspondences, double threshold_rad) {
  std::vector<int> inliers;
  for (size_t i = 0; i < correspondences.size(); ++i) {
    const auto& c = correspondences[i];
    if (solver == EssentialSolver::kPlanarFourPoint && c.reference[1] * c.query[1] <= 0) continue;
    if (EpipolarAngularError(essential, c) < threshold_rad) inliers.push_back(static_cast<int>(i));
  }
  return inliers;
}

// The inliers that triangulate in front of both panoramas under the chosen motion (cheirality).
// Rays whose parallax is within a few noise thresholds (distant points, small baselines) say
// nothing about the side and are kept.
std::vector<int> InFront(const PlanarMotion& motion, std::span<const BearingCorrespondence> correspondences,
                         const std::vector<int>& inliers, double threshold_rad) {
  const cv::Matx33d rotation = RotationAboutVertical(motion.yaw_rad);
  const cv::Vec3d t(std::sin(motion.translation_direction_rad), 0,
                    std::cos(motion.translation_direction_rad));
  const double min_parallax_sine = std::sin(4 * threshold_rad);
  std::vector<int> kept;
  for (int i : inliers) {
    const auto& c = correspondences[static_cast<size_t>(i)];
    const cv::Vec3d a = Unit(c.reference), b = rotation * Unit(c.query);
    double lr = 0, lq = 0;
    if (cv::norm(a.cross(b)) < min_parallax_sine || !Triangulate(rotation, t, c, &lr, &lq) ||
        (lr > 0 && lq > 0))
      kept.push_back(i);
  }
  return kept;
}

std::optional<cv::Matx33d> Solve(EssentialSolver solver, std::span<const BearingCorrespondence> sample) {
  return solver == EssentialSolver::kPlanarFourPoint ? SolvePlanarEssential(sample)
                                                     : SolveEightPointEssential(sample);
}

PlanarMotion MotionOf(EssentialSolver solver, const cv::Matx33d& essential,
                      std::span<const BearingCorrespondence> inliers) {
  if (solver == EssentialSolver::kPlanarFourPoint) {
    return DisambiguateTranslation(PlanarMotionFromEssential(essential), inliers);
  }
  return DecomposeGeneralEssential(essential, inliers);
}

std::vector<BearingCorrespondence> Subset(std::span<const BearingCorrespondence> all,
                                          const std::vector<int>& indices) {
  std::vector<BearingCorrespondence> subset;
  subset.reserve(indices.size());
  for (int i : indices) subset.push_back(all[static_cast<size_t>(i)]);
  return subset;
}

}  // namespace planar_essential

cv::Matx33d PlanarEssentialFromMotion(const PlanarMotion& motion) {
  const double phi = motion.translation_direction_rad;
  const double relative = motion.yaw_rad - phi;
  // eq. 3.2 with the entries of [t]_x R_y(yaw) for t = (sin phi, 0, cos phi).
  return {0, -std::cos(phi), 0, std::cos(relative), 0, std::sin(relative), 0, std::sin(phi), 0};
}

PlanarMotion PlanarMotionFromEssential(const cv::Matx33d& e) {
  // e12 = -cos phi, e32 = sin phi; (e21, e23) = (cos, sin)(yaw - phi), all times the same scale.
  const double phi = std::atan2(e(2, 1), -e(0, 1));
  const double relative = std::atan2(e(1, 2), e(1, 0));
  return {WrapAngle(phi + relative), WrapAngle(phi)};
}

std::optional<cv::Matx33d> SolvePlanarEssential(std::span<const BearingCorrespondence> correspondences) {
  if (correspondences.size() < 4) return std::nullopt;
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  for (const auto& c : correspondences) {
    if (!planar_essential::Finite(c.reference) || !planar_essential::Finite(c.query)) return std::nullopt;
    const cv::Vec3d p = planar_essential::Unit(c.reference), q = planar_essential::Unit(c.query);
    // eq. 3.4: (y' x, x' y, z' y, y' z) . (e12, e21, e23, e32) = 0, p = reference, p' = query.
    const Eigen::Vector4d row(q[1] * p[0], q[0] * p[1], q[2] * p[1], q[1] * p[2]);
    normal += row * row.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(normal);
  const Eigen::Vector4d values = eigen.eigenvalues();  // ascending: squared singular values
  // Rank < 2: a null space of dimension 3 or more holds matrices of every yaw.
  if (!(values[3] > 1e-12) || values[2] <= 1e-12 * values[3]) return std::nullopt;
  const Eigen::Vector4d x = eigen.eigenvectors().col(0);
  const cv::Matx33d raw(0, x[0], 0, x[1], 0, x[2], 0, x[3], 0);
  // Projection onto the planar essential matrices: rebuild from the motion it encodes.
  return PlanarEssentialFromMotion(PlanarMotionFromEssential(raw));
}

std::optional<cv::Matx33d> SolveEightPointEssential(std::span<const BearingCorrespondence> correspondences) {
  if (correspondences.size() < 8) return std::nullopt;
  Eigen::Matrix<double, 9, 9> normal = Eigen::Matrix<double, 9, 9>::Zero();
  for (const auto& c : correspondences) {
    if (!planar_essential::Finite(c.reference) || !planar_essential::Finite(c.query)) return std::nullopt;
    const cv::Vec3d p = planar_essential::Unit(c.reference), q = planar_essential::Unit(c.query);
    Eigen::Matrix<double, 9, 1> row;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) row[3 * i + j] = p[i] * q[j];  // p^T E q = sum p_i E_ij q_j
    normal += row * row.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eigen(normal);
  const auto values = eigen.eigenvalues();
  if (!(values[8] > 1e-12) || values[1] <= 1e-12 * values[8]) return std::nullopt;
  const auto x = eigen.eigenvectors().col(0);
  Eigen::Matrix3d e;
  e << x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8];
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(e, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d projected =
      svd.matrixU() * Eigen::Vector3d(1, 1, 0).asDiagonal() * svd.matrixV().transpose();
  cv::Matx33d result;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) result(i, j) = projected(i, j);
  return result;
}

double EpipolarAngularError(const cv::Matx33d& essential, const BearingCorrespondence& correspondence) {
  const cv::Vec3d p = planar_essential::Unit(correspondence.reference),
                  q = planar_essential::Unit(correspondence.query);
  const cv::Vec3d plane_in_reference = essential * q;  // normal of q's epipolar plane
  const cv::Vec3d plane_in_query = essential.t() * p;  // normal of p's epipolar plane
  const double nr = cv::norm(plane_in_reference), nq = cv::norm(plane_in_query);
  const double er = nr > 1e-12 ? std::abs(p.dot(plane_in_reference)) / nr : 0.0;
  const double eq = nq > 1e-12 ? std::abs(q.dot(plane_in_query)) / nq : 0.0;
  return std::asin(std::min(1.0, std::max(er, eq)));
}

PlanarMotion DisambiguateTranslation(const PlanarMotion& motion,
                                     std::span<const BearingCorrespondence> correspondences) {
  const cv::Matx33d rotation = planar_essential::RotationAboutVertical(motion.yaw_rad);
  const double phi = motion.translation_direction_rad;
  const cv::Vec3d t(std::sin(phi), 0, std::cos(phi));
  const planar_essential::SideCounts sides = planar_essential::CountSides(rotation, t, correspondences);
  if (sides.front >= sides.behind) return motion;
  return {motion.yaw_rad, WrapAngle(phi + M_PI)};
}

PlanarMotion DecomposeGeneralEssential(const cv::Matx33d& essential,
                                       std::span<const BearingCorrespondence> correspondences) {
  Eigen::Matrix3d e;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) e(i, j) = essential(i, j);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(e, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU(), v = svd.matrixV();
  if (u.determinant() < 0) u = -u;
  if (v.determinant() < 0) v = -v;
  Eigen::Matrix3d w;
  w << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Matrix3d rotations[2] = {u * w * v.transpose(), u * w.transpose() * v.transpose()};
  const Eigen::Vector3d t = u.col(2);
  int best_count = -1;
  PlanarMotion best;
  for (const auto& r_eigen : rotations) {
    cv::Matx33d r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r(i, j) = r_eigen(i, j);
    for (double sign : {1.0, -1.0}) {
      const cv::Vec3d translation(sign * t[0], sign * t[1], sign * t[2]);
      const int count = planar_essential::CountSides(r, translation, correspondences).front;
      if (count > best_count) {
        best_count = count;
        // Yaw of the rotation's projection on R_y: R_y has (0,2) = sin, (2,0) = -sin, cos on (0,0), (2,2).
        best.yaw_rad = WrapAngle(std::atan2(r(0, 2) - r(2, 0), r(0, 0) + r(2, 2)));
        best.translation_direction_rad = WrapAngle(std::atan2(translation[0], translation[2]));
      }
    }
  }
  return best;
}

void EssentialRansacOptions::Check() const {
  auto fail = [](const std::string& field, const std::string& rule, double value) {
    throw std::invalid_argument("EssentialRansacOptions." + field + ": must be " + rule + ", got " +
                                std::to_string(value));
  };
  if (!(inlier_threshold_rad > 0 && inlier_threshold_rad < 0.5))
    fail("inlier_threshold_rad", "in (0, 0.5)", inlier_threshold_rad);
  if (max_iterations < 1) fail("max_iterations", ">= 1", max_iterations);
  if (!(confidence > 0 && confidence < 1)) fail("confidence", "in (0, 1)", confidence);
  if (min_inliers < 1) fail("min_inliers", ">= 1", min_inliers);
}

EssentialRansacResult EstimateEssentialRansac(std::span<const BearingCorrespondence> correspondences,
                                              const EssentialRansacOptions& options) {
  options.Check();
  EssentialRansacResult result;
  const size_t sample_size = options.solver == EssentialSolver::kPlanarFourPoint ? 4 : 8;
  const size_t n = correspondences.size();
  if (n < sample_size) return result;

  std::mt19937_64 random(options.seed);
  std::vector<int> best_inliers;
  cv::Matx33d best_essential = cv::Matx33d::zeros();
  int needed = options.max_iterations;
  std::vector<BearingCorrespondence> sample(sample_size);
  std::vector<size_t> chosen(sample_size);
  int iteration = 0;
  for (; iteration < needed; ++iteration) {
    for (size_t k = 0; k < sample_size; ++k) {
      size_t pick = 0;
      do {
        pick = std::uniform_int_distribution<size_t>(0, n - 1)(random);
      } while (std::find(chosen.begin(), chosen.begin() + static_cast<long>(k), pick) !=
               chosen.begin() + static_cast<long>(k));
      chosen[k] = pick;
      sample[k] = correspondences[pick];
    }
    const auto essential = planar_essential::Solve(options.solver, sample);
    if (!essential) continue;
    std::vector<int> inliers =
        planar_essential::Inliers(options.solver, *essential, correspondences, options.inlier_threshold_rad);
    if (inliers.size() > best_inliers.size()) {
      best_inliers = std::move(inliers);
      best_essential = *essential;
      // Samples needed to draw one all-inlier sample with the requested confidence.
      const double w = static_cast<double>(best_inliers.size()) / static_cast<double>(n);
      const double all_inlier = std::pow(w, static_cast<double>(sample_size));
      if (all_inlier >= 1) {
        needed = iteration + 1;
      } else if (all_inlier > 0) {
        const double k = std::log(1 - options.confidence) / std::log(1 - all_inlier);
        needed = static_cast<int>(std::min(static_cast<double>(options.max_iterations), std::ceil(k)));
      }
    }
  }
  result.iterations = iteration;
  if (best_inliers.size() < sample_size) return result;

  // Least squares on all inliers (the thesis' solver is linear, so this is the same solver).
  for (int round = 0; options.refine && round < 3; ++round) {
    const auto refined =
        planar_essential::Solve(options.solver, planar_essential::Subset(correspondences, best_inliers));
    if (!refined) break;
    std::vector<int> inliers =
        planar_essential::Inliers(options.solver, *refined, correspondences, options.inlier_threshold_rad);
    if (inliers.size() < best_inliers.size()) break;
    const bool grew = inliers.size() > best_inliers.size();
    best_inliers = std::move(inliers);
    best_essential = *refined;
    if (!grew) break;
  }
  const PlanarMotion motion = planar_essential::MotionOf(
      options.solver, best_essential, planar_essential::Subset(correspondences, best_inliers));
  // Evidence counts only correspondences in front of both panoramas: RANSAC's consensus also
  // holds matches on the wrong side of the baseline, which no real point can produce.
  if (options.solver == EssentialSolver::kPlanarFourPoint)
    best_inliers =
        planar_essential::InFront(motion, correspondences, best_inliers, options.inlier_threshold_rad);
  if (static_cast<int>(best_inliers.size()) < options.min_inliers) return result;
  result.found = true;
  result.essential = best_essential;
  result.inliers = std::move(best_inliers);
  result.motion = motion;
  return result;
}

}  // namespace robotd::navigation
