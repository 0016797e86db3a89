#pragma once
// The epipolar geometry of two panoramas taken on a flat floor (thesis ch. 3.2, eqs. 3.2-3.4).
//
// Frames: each panorama's frame is the one of navigation/place_signature.h, x = sin(bearing) (to
// the left), y up, z = cos(bearing) (the robot's heading at capture). A feature is the cylinder
// point p = (sin b, tan e, cos b) (eq. 3.3), a direction with positive scale.
//
// Motion: a point X_q in the query frame is X_r = R X_q + t in the reference frame, with
//   R = R_y(yaw)  (rotation about the vertical axis: it adds `yaw` to every bearing), and
//   t = d (sin phi, 0, cos phi)  (the query's camera centre in the reference frame, d >= 0).
// So yaw = query heading - reference heading (the visual compass of the homing issue) and phi is
// the bearing, seen from the reference panorama in its own frame, at which the query was taken.
//
// Epipolar constraint: p_r^T E p_q = 0 with E = [t]_x R, which for planar motion is
//   E = [[0, e12, 0], [e21, 0, e23], [0, e32, 0]]                              (eq. 3.2)
//   e12 = -cos phi, e32 = sin phi, e21 = cos(yaw - phi), e23 = sin(yaw - phi)   (d = 1)
// and p_r^T E p_q = e12 y_q x_r + e21 x_q y_r + e23 z_q y_r + e32 y_q z_r: the row
// (y' x, x' y, z' y, y' z) of eq. 3.4 with p = p_r (the thesis' first panorama) and p' = p_q.
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <vector>

namespace robotd::navigation {

// One matched feature: its cylinder point in the reference and in the query panorama.
struct BearingCorrespondence {
  cv::Vec3d reference;  // p (eq. 3.3), any positive scale
  cv::Vec3d query;      // p'
};

// Rotation about the vertical axis and direction of the horizontal translation (see above).
struct PlanarMotion {
  double yaw_rad = 0;                    // query heading - reference heading, (-pi, pi]
  double translation_direction_rad = 0;  // bearing of the query's position in the reference frame
};

// E = [t]_x R_y(yaw) for a unit translation at translation_direction_rad (eq. 3.2).
cv::Matx33d PlanarEssentialFromMotion(const PlanarMotion& motion);

// The motion encoded by a matrix of the form of eq. 3.2 (any scale; the non-planar entries are
// ignored). The sign of E leaves the yaw unchanged and turns the translation by pi, so the
// direction returned is one of two; DisambiguateTranslation() picks it by cheirality.
PlanarMotion PlanarMotionFromEssential(const cv::Matx33d& essential);

// Linear solution of eq. 3.4 over all correspondences (at least 4; the thesis' 4-point algorithm
// when given 4), projected onto the planar essential matrices (equal singular values). Returns
// nullopt for degenerate input: fewer than 4 correspondences, non-finite points, or a system of
// rank < 2 (e.g. every point on the horizon, y = 0, where eq. 3.4 has only zero rows, or repeated
// points). A rank-2 system is pure rotation (or a critical configuration): any solution then has
// the right yaw and an arbitrary translation, and one of them is returned.
std::optional<cv::Matx33d> SolvePlanarEssential(std::span<const BearingCorrespondence> correspondences);

// The general (non-planar) linear 8-point algorithm on unit directions (Hartley and Zisserman
// 2004, normalized by scaling every point to the unit sphere), singular values forced to (1, 1, 0).
// Offered for comparison with the 4-point solver (thesis Table 3.1). nullopt below 8 points or
// for a system of rank < 8.
std::optional<cv::Matx33d> SolveEightPointEssential(std::span<const BearingCorrespondence> correspondences);

// Angle (radians) between each ray and the epipolar plane the other ray defines; the larger of
// the two. 0 for a correspondence that satisfies p_r^T E p_q = 0.
double EpipolarAngularError(const cv::Matx33d& essential, const BearingCorrespondence& correspondence);

// Chooses t or -t for the rotation R_y(yaw): the sign for which more of the correspondences
// triangulate in front of both panoramas (positive depth along both rays). For pure rotation
// either sign is as good and the given one is kept.
PlanarMotion DisambiguateTranslation(const PlanarMotion& motion,
                                     std::span<const BearingCorrespondence> correspondences);

// The general decomposition of an essential matrix into R and t (four candidates, Hartley and
// Zisserman 2004, sec. 9.6.2) chosen by cheirality, reduced to the planar motion: the yaw of the
// rotation's projection on the vertical axis and the bearing of t's horizontal part. Used with
// the 8-point solver.
PlanarMotion DecomposeGeneralEssential(const cv::Matx33d& essential,
                                       std::span<const BearingCorrespondence> correspondences);

enum class EssentialSolver {
  kPlanarFourPoint,  // eqs. 3.2-3.4, flat floor (thesis default)
  kEightPoint,       // general motion, for comparison (Table 3.1, first columns)
};

struct EssentialRansacOptions {
  EssentialSolver solver = EssentialSolver::kPlanarFourPoint;  // thesis 3.2: the 4-point version
  // A correspondence is an inlier when EpipolarAngularError < this, radians. 0.005 rad = 3.9 px
  // at the 772.5 px focal length of the 45-degree shots; tuned on multi_room (docs/localization.md).
  double inlier_threshold_rad = 0.005;
  int max_iterations = 500;   // samples drawn at most
  double confidence = 0.999;  // stop once an all-inlier sample was drawn with this probability
  // Below this many inliers no model is reported: RANSAC on pure outliers always finds a few.
  int min_inliers = 8;
  bool refine = true;  // re-solve on all inliers of the best sample, keep it if it has more inliers
  uint64_t seed = 1;   // the sample generator's seed (repeatable results)

  // Throws std::invalid_argument naming the field.
  void Check() const;
};

struct EssentialRansacResult {
  bool found = false;  // a model with at least min_inliers inliers
  cv::Matx33d essential = cv::Matx33d::zeros();
  PlanarMotion motion;  // yaw and translation direction of `essential`
  // Indices into the correspondences, ascending: within the threshold, elevations of equal sign
  // and in front of both panoramas (both checks for the 4-point solver only).
  std::vector<int> inliers;
  int iterations = 0;  // samples drawn
};

// RANSAC over the correspondences with the chosen minimal solver (4 or 8 points); the inlier
// count is the evidence of thesis 3.2. Pure and repeatable for a given seed.
EssentialRansacResult EstimateEssentialRansac(std::span<const BearingCorrespondence> correspondences,
                                              const EssentialRansacOptions& options = {});

}  // namespace robotd::navigation
