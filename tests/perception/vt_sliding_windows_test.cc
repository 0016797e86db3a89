#include <gtest/gtest.h>

#include <stdexcept>

#include "perception/vocabulary_tree/sliding_windows.h"

namespace robotd::perception {
namespace {

TEST(SlidingWindows, ThesisGridOnVgaFrame) {
  const auto windows = SlidingWindows({640, 480}, {});
  // Widths 140..220 give 26+25+24+23+22 = 120 positions across, heights 18+17+16+15+14 = 80 down.
  EXPECT_EQ(windows.size(), 120u * 80u);
  for (const cv::Rect& w : windows) {
    EXPECT_EQ(w.x % 20, 0);
    EXPECT_EQ(w.y % 20, 0);
    EXPECT_GE(w.width, 140);
    EXPECT_LE(w.width, 220);
    EXPECT_LE(w.x + w.width, 640);
    EXPECT_LE(w.y + w.height, 480);
  }
  EXPECT_EQ(windows.front(), cv::Rect(0, 0, 140, 140));
}

TEST(SlidingWindows, SmallImageHasNoWindowsAndBadOptionsThrow) {
  EXPECT_TRUE(SlidingWindows({100, 100}, {}).empty());
  SlidingWindowOptions options;
  options.min_side_px = 150;  // not a multiple of 20
  EXPECT_THROW(SlidingWindows({640, 480}, options), std::invalid_argument);
  options = {};
  options.max_side_px = 100;
  EXPECT_THROW(SlidingWindows({640, 480}, options), std::invalid_argument);
  options = {};
  options.step_px = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace robotd::perception
