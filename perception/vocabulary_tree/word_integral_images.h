#pragma once
// Integral images of visual-word occurrences (Viola and Jones 2001; thesis eq. 6.6): for every
// word present in the frame, the number of its occurrences above and left of each grid point.
// The histogram of any grid-aligned window then takes four look-ups per word:
//   H_i = I_i(W_br) + I_i(W_tl) - I_i(W_tr) - I_i(W_bl).
// The cost per window is O(words in the frame), independent of the features in the window; the
// thesis notes this pays only when features outnumber the vocabulary in play.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "perception/vocabulary_tree/frame_words.h"

namespace robotd::perception {

class WordIntegralImages {
 public:
  // Grid of `cell_px` cells over `image_size`; a feature at x falls in cell floor(x / cell_px).
  // Features outside the image are ignored. Throws std::invalid_argument for cell_px < 1 or
  // more than 65535 features (counts are 16-bit).
  WordIntegralImages(const FrameWords& frame, cv::Size image_size, int cell_px);

  // Word counts of a window whose corners lie on the grid (multiples of cell_px, inside the
  // grid); asserted.
  WordHistogram Count(const cv::Rect& window) const;
  int FeatureCount(const cv::Rect& window) const;

  int cell_px() const { return cell_px_; }
  size_t word_count() const { return words_.size(); }
  size_t MemoryBytes() const { return table_.size() * sizeof(uint16_t); }

 private:
  const uint16_t* At(int grid_x, int grid_y) const {
    return &table_[(static_cast<size_t>(grid_y) * (columns_ + 1) + grid_x) * stride_];
  }

  int cell_px_;
  int columns_;  // cells across; grid points 0..columns_
  int rows_;
  size_t stride_;                // words + 1 (the last channel counts features)
  std::vector<uint32_t> words_;  // sorted node ids of the channels
  // Grid-point-major: the entries of one grid point for all channels are contiguous, so a window
  // reads four contiguous runs.
  std::vector<uint16_t> table_;
};

}  // namespace robotd::perception
