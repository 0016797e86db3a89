#pragma once
// The picture of thesis Fig. 4.5: the room's plan (walls, posters, furniture from the World when
// one is given), the grid of panoramas as circles, and from each one a line along its estimated
// home vector towards the chosen home (drawn red).
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "drivers/sim/world.h"
#include "navigation/homing_evaluation/grid_homing_score.h"

namespace robotd::tools {

struct FieldPlotInput {
  const drivers::sim::World* world = nullptr;  // optional plan
  std::vector<cv::Point2d> positions_m;
  std::vector<navigation::GridHomeVector> vectors;  // all pairs; those towards `home` are drawn
  int home = 0;
  std::string title;
};

cv::Mat DrawHomeVectorField(const FieldPlotInput& input);

}  // namespace robotd::tools
