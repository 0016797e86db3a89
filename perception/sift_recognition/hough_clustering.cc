#include "perception/sift_recognition/hough_clustering.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>

#include "core/options_check.h"

namespace robotd::perception {
namespace {

// Bin coordinates packed into one 64-bit key: view 20 bits, scale 8, orientation 6, x 15, y 15.
struct BinIndex {
  uint32_t view;
  int scale, orientation, x, y;
};

constexpr int kLocationBias = 1 << 14;  // x/y bins are stored with this offset
constexpr int kScaleBias = 1 << 7;

bool InPackRange(const BinIndex& b) {
  return b.view < (1u << 20) && b.scale > -kScaleBias && b.scale < kScaleBias - 1 &&
         b.x > -kLocationBias + 1 && b.x < kLocationBias - 2 && b.y > -kLocationBias + 1 &&
         b.y < kLocationBias - 2;
}

uint64_t Pack(const BinIndex& b) {
  return (static_cast<uint64_t>(b.view) << 44) | (static_cast<uint64_t>(b.scale + kScaleBias) << 36) |
         (static_cast<uint64_t>(b.orientation) << 30) | (static_cast<uint64_t>(b.x + kLocationBias) << 15) |
         static_cast<uint64_t>(b.y + kLocationBias);
}

BinIndex Unpack(uint64_t key) {
  BinIndex b;
  b.view = static_cast<uint32_t>(key >> 44);
  b.scale = static_cast<int>((key >> 36) & 0xff) - kScaleBias;
  b.orientation = static_cast<int>((key >> 30) & 0x3f);
  b.x = static_cast<int>((key >> 15) & 0x7fff) - kLocationBias;
  b.y = static_cast<int>(key & 0x7fff) - kLocationBias;
  return b;
}

// The two bins nearest to a continuous coordinate in bin units: floor(u - 0.5) and the next.
int LowerNearestBin(double u) { return static_cast<int>(std::floor(u - 0.5)); }

}  // namespace

void HoughOptions::Check() const {
  // At most 63 orientation bins fit the packed bin key.
  OptionsCheck("HoughOptions")
      .InRange("orientation_bin_rad", orientation_bin_rad, 2 * std::numbers::pi / 63.4, 2 * std::numbers::pi)
      .That(scale_bin_factor > 1, "scale_bin_factor",
            "must be > 1, got " + FormatOptionNumber(scale_bin_factor))
      .Positive("location_bin_fraction", location_bin_fraction)
      .AtLeast("min_votes", min_votes, 1);
}

std::vector<HoughCluster> ClusterPoseVotes(std::span<const PoseVote> votes,
                                           std::span<const HoughViewGeometry> views,
                                           const HoughOptions& options) {
  options.Check();
  const int orientation_bins =
      std::max(1, static_cast<int>(std::lround(2 * std::numbers::pi / options.orientation_bin_rad)));
  const double orientation_bin = 2 * std::numbers::pi / orientation_bins;
  const double log_scale_bin = std::log(options.scale_bin_factor);

  std::unordered_map<uint64_t, std::vector<int>> bins;
  bins.reserve(votes.size() * 16);
  for (size_t i = 0; i < votes.size(); ++i) {
    const PoseVote& vote = votes[i];
    if (vote.view >= views.size())
      throw std::invalid_argument("ClusterPoseVotes: vote " + std::to_string(i) + " names view " +
                                  std::to_string(vote.view) + " of " + std::to_string(views.size()));
    if (!(vote.model_scale > 0) || !(vote.frame_scale > 0))
      throw std::invalid_argument("ClusterPoseVotes: vote " + std::to_string(i) +
                                  " has a non-positive scale");
    const HoughViewGeometry& view = views[vote.view];
    const double scale = vote.frame_scale / vote.model_scale;
    double rotation =
        std::remainder(vote.frame_orientation_rad - vote.model_orientation_rad, 2 * std::numbers::pi);
    if (rotation < 0) rotation += 2 * std::numbers::pi;
    // The predicted frame position of the view's reference point under the similarity pose.
    const double c = std::cos(rotation), s = std::sin(rotation);
    const double dx = view.center.x - vote.model_position.x, dy = view.center.y - vote.model_position.y;
    const double center_x = vote.frame_position.x + scale * (c * dx - s * dy);
    const double center_y = vote.frame_position.y + scale * (s * dx + c * dy);

    const double u_scale = std::log(scale) / log_scale_bin;
    const double u_orientation = rotation / orientation_bin;
    const int scale0 = LowerNearestBin(u_scale);
    const int orientation0 = LowerNearestBin(u_orientation);
    for (int scale_bin = scale0; scale_bin <= scale0 + 1; ++scale_bin) {
      // Location bins are sized at the bin's scale so that one (scale, x, y) bin is one region.
      const double location_bin =
          options.location_bin_fraction * view.size_px * std::pow(options.scale_bin_factor, scale_bin);
      const int x0 = LowerNearestBin(center_x / location_bin);
      const int y0 = LowerNearestBin(center_y / location_bin);
      for (int o = orientation0; o <= orientation0 + 1; ++o) {
        const int orientation = ((o % orientation_bins) + orientation_bins) % orientation_bins;
        for (int x = x0; x <= x0 + 1; ++x)
          for (int y = y0; y <= y0 + 1; ++y) {
            const BinIndex bin{vote.view, scale_bin, orientation, x, y};
            if (!InPackRange(bin)) continue;  // absurd poses (far outside any frame) do not vote
            std::vector<int>& members = bins[Pack(bin)];
            // With 2 orientation bins of a 1-bin circle both are the same bin: vote once.
            if (members.empty() || members.back() != static_cast<int>(i))
              members.push_back(static_cast<int>(i));
          }
      }
    }
  }

  const size_t min_votes = static_cast<size_t>(std::max(1, options.min_votes));
  std::vector<HoughCluster> clusters;
  for (const auto& [key, members] : bins) {
    if (members.size() < min_votes) continue;
    const BinIndex bin = Unpack(key);
    if (options.non_maxima_suppression) {
      bool is_maximum = true;
      for (int ds = -1; ds <= 1 && is_maximum; ++ds) {
        // Location bins are sized per scale bin: the neighbours in scale s' are the bins around
        // this bin's centre measured in the bin size of s'.
        const double size_ratio = std::pow(options.scale_bin_factor, -ds);
        const int x_center = static_cast<int>(std::floor((bin.x + 0.5) * size_ratio));
        const int y_center = static_cast<int>(std::floor((bin.y + 0.5) * size_ratio));
        for (int dor = -1; dor <= 1 && is_maximum; ++dor)
          for (int nx = x_center - 1; nx <= x_center + 1 && is_maximum; ++nx)
            for (int ny = y_center - 1; ny <= y_center + 1 && is_maximum; ++ny) {
              BinIndex neighbour{
                  bin.view, bin.scale + ds,
                  ((bin.orientation + dor) % orientation_bins + orientation_bins) % orientation_bins, nx, ny};
              if (!InPackRange(neighbour)) continue;
              const uint64_t neighbour_key = Pack(neighbour);
              if (neighbour_key == key) continue;  // orientation wrapped onto itself
              const auto it = bins.find(neighbour_key);
              if (it == bins.end()) continue;
              // Plateaus keep exactly one bin: the one with the smallest key.
              if (it->second.size() > members.size() ||
                  (it->second.size() == members.size() && neighbour_key < key))
                is_maximum = false;
            }
      }
      if (!is_maximum) continue;
    }
    clusters.push_back(HoughCluster{.view = bin.view,
                                    .votes = members,
                                    .scale_bin = bin.scale,
                                    .orientation_bin = bin.orientation,
                                    .x_bin = bin.x,
                                    .y_bin = bin.y});
  }
  std::sort(clusters.begin(), clusters.end(), [](const HoughCluster& a, const HoughCluster& b) {
    if (a.votes.size() != b.votes.size()) return a.votes.size() > b.votes.size();
    if (a.view != b.view) return a.view < b.view;
    return std::tie(a.scale_bin, a.orientation_bin, a.x_bin, a.y_bin) <
           std::tie(b.scale_bin, b.orientation_bin, b.x_bin, b.y_bin);
  });
  return clusters;
}

}  // namespace robotd::perception
