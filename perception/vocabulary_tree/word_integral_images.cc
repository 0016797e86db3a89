#include "perception/vocabulary_tree/word_integral_images.h"

#include <algorithm>
#include <cassert>
#include <limits>
#include <stdexcept>
#include <string>

namespace robotd::perception {

WordIntegralImages::WordIntegralImages(const FrameWords& frame, cv::Size image_size, int cell_px)
    : cell_px_(cell_px) {
  if (cell_px < 1)
    throw std::invalid_argument("WordIntegralImages: cell_px must be >= 1 (got " + std::to_string(cell_px) +
                                ")");
  if (frame.size() > std::numeric_limits<uint16_t>::max()) {
    throw std::invalid_argument("WordIntegralImages: more than 65535 features (" +
                                std::to_string(frame.size()) + ")");
  }
  columns_ = (image_size.width + cell_px - 1) / cell_px;
  rows_ = (image_size.height + cell_px - 1) / cell_px;
  words_ = frame.words;
  std::sort(words_.begin(), words_.end());
  words_.erase(std::unique(words_.begin(), words_.end()), words_.end());
  stride_ = words_.size() + 1;
  table_.assign(static_cast<size_t>(columns_ + 1) * (rows_ + 1) * stride_, 0);

  // Occurrences per cell, stored at the cell's bottom-right grid point...
  for (size_t i = 0; i < frame.size(); ++i) {
    const cv::Point2f& p = frame.positions[i];
    if (!(p.x >= 0 && p.y >= 0 && p.x < image_size.width && p.y < image_size.height)) continue;
    const int cx = std::min(columns_ - 1, static_cast<int>(p.x) / cell_px);
    const int cy = std::min(rows_ - 1, static_cast<int>(p.y) / cell_px);
    uint16_t* cell = &table_[(static_cast<size_t>(cy + 1) * (columns_ + 1) + cx + 1) * stride_];
    for (uint32_t e = frame.word_offsets[i]; e < frame.word_offsets[i + 1]; ++e) {
      const auto channel = std::lower_bound(words_.begin(), words_.end(), frame.words[e]) - words_.begin();
      ++cell[channel];
    }
    ++cell[stride_ - 1];
  }
  // ...then summed: I(x, y) = c(x, y) + I(x - 1, y) + I(x, y - 1) - I(x - 1, y - 1), channel by
  // channel in contiguous runs.
  for (int y = 1; y <= rows_; ++y) {
    for (int x = 1; x <= columns_; ++x) {
      uint16_t* here = &table_[(static_cast<size_t>(y) * (columns_ + 1) + x) * stride_];
      const uint16_t* left = here - stride_;
      const uint16_t* up = here - (columns_ + 1) * stride_;
      const uint16_t* up_left = up - stride_;
      for (size_t c = 0; c < stride_; ++c)
        here[c] = static_cast<uint16_t>(here[c] + left[c] + up[c] - up_left[c]);
    }
  }
}

WordHistogram WordIntegralImages::Count(const cv::Rect& window) const {
  assert(window.x % cell_px_ == 0 && window.y % cell_px_ == 0 && window.width % cell_px_ == 0 &&
         window.height % cell_px_ == 0);
  const int x0 = window.x / cell_px_, y0 = window.y / cell_px_;
  const int x1 = x0 + window.width / cell_px_, y1 = y0 + window.height / cell_px_;
  assert(x0 >= 0 && y0 >= 0 && x1 <= columns_ && y1 <= rows_);
  const uint16_t* br = At(x1, y1);
  const uint16_t* tl = At(x0, y0);
  const uint16_t* tr = At(x1, y0);
  const uint16_t* bl = At(x0, y1);
  WordHistogram histogram;
  for (size_t c = 0; c + 1 < stride_; ++c) {
    // eq. 6.6; 16-bit wrap-around cancels because the true count is in [0, 65535].
    const auto count = static_cast<uint16_t>(br[c] + tl[c] - tr[c] - bl[c]);
    if (count != 0) histogram.push_back({words_[c], count});
  }
  return histogram;
}

int WordIntegralImages::FeatureCount(const cv::Rect& window) const {
  const int x0 = window.x / cell_px_, y0 = window.y / cell_px_;
  const int x1 = x0 + window.width / cell_px_, y1 = y0 + window.height / cell_px_;
  assert(x0 >= 0 && y0 >= 0 && x1 <= columns_ && y1 <= rows_);
  const size_t c = stride_ - 1;
  return static_cast<uint16_t>(At(x1, y1)[c] + At(x0, y0)[c] - At(x1, y0)[c] - At(x0, y1)[c]);
}

}  // namespace robotd::perception
