#pragma once
// The evaluation of thesis ch. 4.3.2 on a grid of panoramas with known positions: the home vector
// from every panorama to every other one, its angular error against the geometric home direction
// (eq. 4.4), and the statistics of Table 4.4 (mean, median, standard deviation, score eq. 4.5,
// best home), plus the shares under 90 and 10 degrees that the text quotes.
#include <opencv2/core.hpp>
#include <vector>

#include "navigation/average_landmark_vector.h"

namespace robotd::navigation {

// eq. 4.4: the smaller angle between two directions, radians in [0, pi].
double AngularErrorRad(double a_rad, double b_rad);

// One panorama of the grid: where it was taken, the robot heading then, and its ALV (own frame).
struct GridAlv {
  cv::Point2d position_m;
  double heading_rad = 0;
  AverageLandmarkVector alv;
};

struct GridHomeVector {
  int current = 0, home = 0;  // indices into the grid
  double estimated_rad = 0;   // home vector direction, world frame (heading alignment)
  double true_rad = 0;        // direction from current to home, world frame
  double error_rad = 0;       // eq. 4.4; pi/2 (a guess) when either panorama has no feature
  bool valid = true;          // false when either panorama had no feature
};

// All n (n - 1) ordered pairs (ALV home vectors are antisymmetric, so each unordered pair
// appears twice with the same error, as in the n(n-1) of eq. 4.5).
std::vector<GridHomeVector> HomeVectorsOnGrid(const std::vector<GridAlv>& grid);

struct GridHomingScore {
  int panoramas = 0;
  int pairs = 0;
  int invalid_pairs = 0;
  double mean_deg = 0, median_deg = 0, std_deg = 0;  // of the errors; std with n - 1
  double score = 0;                                  // eq. 4.5: 1 - sum(errors) / (180 n (n - 1))
  double below_90 = 0;                               // fraction of pairs with error <= 90 degrees
  double below_10 = 0;                               // fraction with error <= 10 degrees
  int best_home = -1;                                // the home with the smallest mean error (Table 4.4 "bh")
  double best_home_mean_deg = 0;
};

GridHomingScore ScoreHomingGrid(const std::vector<GridHomeVector>& vectors, int panoramas);

}  // namespace robotd::navigation
