// evaluate_homing: ALV homing (thesis ch. 4) on a grid of panoramas with known positions. For
// every detector and elevation filter it computes the home vector between all pairs and prints
// the thesis' Table 4.4 statistics (mean / median / std of the angular error eq. 4.4, score
// eq. 4.5, best home) with the shares under 90 and 10 degrees, the time per home vector with and
// without feature extraction, and writes a Fig. 4.5 picture of the field towards the best home.
//   evaluate_homing --world config/worlds/square_room.toml --out out/homing
//   evaluate_homing --bob path/to/database_folder            (BoB ImageDatabase grid)
//   evaluate_homing --csv panoramas.csv --world plan.toml    (file, x_m, y_m, heading_deg)
// Exit: 0 done, 1 failure, 2 usage.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/enum_names.h"
#include "core/tool_main.h"
#include "drivers/sim/world_file.h"
#include "navigation/average_landmark_vector.h"
#include "navigation/homing_evaluation/grid_database.h"
#include "navigation/homing_evaluation/grid_homing_score.h"
#include "navigation/matched_alv.h"
#include "navigation/unwrapped_panorama.h"
#include "tools/evaluate_homing/field_plot.h"
#include "tools/evaluate_homing/grid_source.h"

namespace {

using namespace robotd;
using navigation::ElevationFilter;

double CpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

struct Row {
  std::string dataset, filter, detector;
  navigation::GridHomingScore score;
};

std::string DetectorLabel(const std::string& detectors) {
  if (detectors == "M") return "MSER";
  if (detectors == "D") return "DoG";
  return detectors;
}

constexpr EnumName<ElevationFilter> kFilterLabels[] = {{ElevationFilter::kFull, "not filtered"},
                                                       {ElevationFilter::kLowerHalf, "lower half"},
                                                       {ElevationFilter::kUpperHalf, "upper half"}};

std::string FilterLabel(ElevationFilter filter, double band_deg) {
  if (filter == ElevationFilter::kAroundHorizon) return fmt::format("band {:g}", band_deg);
  return NameIn(kFilterLabels, filter, "?");
}

std::string FileSafe(std::string text) {
  for (char& c : text) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ALV homing on a grid of panoramas: thesis Table 4.4 statistics and Fig. 4.5 field"};
  std::string world_file, bob_folder, csv_file, out_dir, save_database, home_label, geometry_name = "auto";
  std::vector<std::string> detectors{"M", "D"};
  std::vector<std::string> filters{"full", "lower", "upper"};
  double band_deg = 20;
  std::vector<double> bin_degs{0, 3};
  tools::WorldGridOptions grid;
  std::vector<double> region;
  double horizon_row = -1, vertical_scale = -1, forward_column = -1;
  int max_panoramas = 0;
  std::vector<std::string> matched_modes;
  double max_bearing_change_deg = 90;
  int matched_min_matches = 5;
  double consensus_tolerance_deg = 1;
  std::string pairs_out;
  std::string fallback_filter = "full";
  double matched_ratio = 0.8;
  app.add_option("--world", world_file,
                 "World file: renders the grid in it (or, with --bob/--csv, draws its plan)")
      ->check(CLI::ExistingFile);
  auto* bob = app.add_option("--bob", bob_folder,
                             "BoB ImageDatabase folder (database_entries.csv, database_metadata.yaml)")
                  ->check(CLI::ExistingDirectory);
  auto* csv = app.add_option("--csv", csv_file, "CSV of panoramas: file, x_m, y_m, heading_deg")
                  ->check(CLI::ExistingFile);
  bob->excludes(csv);
  app.add_option("--detectors", detectors, "Detector combinations (M = MSER, D = DoG, ...)");
  app.add_option("--filters", filters, "Elevation filters: full, lower, upper, band");
  app.add_option("--band-deg", band_deg,
                 "Half width of the band filter around the horizon, degrees (ch. 4.3.3)")
      ->check(CLI::Range(1.0, 90.0));
  app.add_option(
         "--bin-deg", bin_degs,
         "Bearing sectors counted once (AlvOptions.bearing_bin_rad), degrees, one row each; 0: every feature "
         "(the thesis' ALV); default 0 and 3 (3 tuned on the square room)")
      ->check(CLI::Range(0.0, 45.0));
  app.add_option("--matched", matched_modes,
                 "Also the ALV over matched landmarks (navigation/matched_alv.h), one row per filter and mode: "
                 "plain (eq. 4.3 on the matches), corrected (with M^-1), consensus (corrected, on the matches "
                 "the consensus filter keeps)")
      ->check(CLI::IsMember({"plain", "corrected", "consensus"}));
  app.add_option("--consensus-tolerance-deg", consensus_tolerance_deg,
                 "Matched ALV, consensus mode: widening of each match's arc, degrees")
      ->check(CLI::Range(0.0, 45.0));
  app.add_option("--max-bearing-change-deg", max_bearing_change_deg,
                 "Matched ALV: drop matches whose aligned bearings differ by more, degrees")
      ->check(CLI::Range(1.0, 180.0));
  app.add_option("--matched-min-matches", matched_min_matches,
                 "Matched ALV: fewer matches left after the bearing check and the consensus filter fall back to "
                 "the bearing-sector ALV (bins 3)")
      ->check(CLI::Range(2, 100000));
  app.add_option("--matched-ratio", matched_ratio, "Matched ALV: Lowe ratio of the descriptor matches")
      ->check(CLI::Range(0.1, 1.0));
  app.add_option("--fallback-filter", fallback_filter,
                 "Matched ALV: elevation filter of the bearing-sector ALV (bins 3) used with too few matches")
      ->check(CLI::IsMember({"full", "lower", "upper", "band"}));
  app.add_option("--pairs-out", pairs_out,
                 "Write every matched-ALV pair (mode, filter, current, home, distance, matches, consensus, "
                 "error, fell_back: 1 when the bearing-sector ALV's error is given) as CSV");
  app.add_option("--spacing", grid.spacing_m, "Grid spacing in metres (default per world: 0.5, lab 1.0)");
  app.add_option("--margin", grid.margin_m, "Least clearance of grid points from obstacles, metres");
  app.add_option("--region", region, "Grid region X0 Y0 X1 Y1 in metres (default per world)")->expected(4);
  app.add_option("--panorama-width", grid.view.width_px, "Rendered panorama width, pixels")
      ->check(CLI::Range(256, 8192));
  app.add_option("--geometry", geometry_name,
                 "Rows of file panoramas: cylindrical, equirectangular, auto (rendered: cylindrical; files: "
                 "equirectangular)");
  app.add_option("--horizon-row", horizon_row, "Row of the horizon in file panoramas (default: the centre)");
  app.add_option("--vertical-scale", vertical_scale,
                 "Pixels per radian (equirect.) / per tan (cyl.); default width / 2 pi");
  app.add_option("--forward-column", forward_column, "Column of bearing 0 (default: the centre)");
  app.add_option("--max-panoramas", max_panoramas, "Use only the first N panoramas (0: all)");
  app.add_option("--home", home_label, "Label of the home drawn in the pictures (default: the best home)");
  app.add_option("--out", out_dir, "Folder for the field pictures");
  app.add_option("--save-database", save_database,
                 "Write the rendered grid as a BoB ImageDatabase to this folder");
  CLI11_PARSE(app, argc, argv);
  if (world_file.empty() && bob_folder.empty() && csv_file.empty()) {
    std::cerr << "evaluate_homing: give --world, --bob or --csv\n";
    return 2;
  }
  cv::setNumThreads(1);  // CPU times below are single-threaded

  return robotd::RunTool("evaluate_homing", [&]() -> int {
    std::optional<drivers::sim::World> world;
    if (!world_file.empty()) world = drivers::sim::LoadWorld(world_file);
    if (region.size() == 4)
      grid.region = cv::Rect2d(region[0], region[1], region[2] - region[0], region[3] - region[1]);

    // The panoramas.
    std::string dataset;
    std::vector<navigation::GridPanorama> panoramas;
    std::vector<cv::Mat> images;
    navigation::UnwrappedPanoramaGeometry geometry;
    double render_seconds = 0;
    if (bob_folder.empty() && csv_file.empty()) {
      dataset = world->name;
      const double start = CpuSeconds();
      for (const cv::Point2d& p : tools::WorldGridPositions(*world, grid)) {
        navigation::GridPanorama panorama;
        panorama.position_m = p;
        panorama.heading_rad = grid.heading_rad;
        panorama.label = fmt::format("{:.2f},{:.2f}", p.x, p.y);
        panoramas.push_back(panorama);
      }
      if (max_panoramas > 0 && static_cast<int>(panoramas.size()) > max_panoramas)
        panoramas.resize(max_panoramas);
      for (const auto& panorama : panoramas) {
        images.push_back(drivers::sim::RenderPanorama(
            *world, {panorama.position_m.x, panorama.position_m.y, grid.camera_height_m},
            panorama.heading_rad, grid.view));
      }
      render_seconds = CpuSeconds() - start;
      if (geometry_name == "equirectangular") {
        throw std::invalid_argument("--geometry: rendered panoramas are cylindrical");
      }
      if (!save_database.empty()) {
        tools::WriteBobImageDatabase(save_database, images, panoramas,
                                     grid.spacing_m > 0 ? grid.spacing_m : tools::DefaultSpacingM(*world));
      }
    } else {
      const navigation::GridDatabase database = bob_folder.empty()
                                                    ? navigation::ReadPanoramaCsv(csv_file)
                                                    : navigation::ReadBobImageDatabase(bob_folder);
      if (database.needs_unwrapping)
        std::cerr << "evaluate_homing: warning: the database says needsUnwrapping\n";
      dataset = database.name;
      panoramas = database.panoramas;
      if (max_panoramas > 0 && static_cast<int>(panoramas.size()) > max_panoramas)
        panoramas.resize(max_panoramas);
      for (const auto& panorama : panoramas) {
        cv::Mat image = cv::imread(panorama.image_file.string(), cv::IMREAD_COLOR);
        if (image.empty())
          throw FileError(fmt::format("{}: cannot read the image", panorama.image_file.string()));
        images.push_back(image);
      }
      geometry.vertical = geometry_name == "cylindrical"
                              ? navigation::UnwrappedPanoramaGeometry::Vertical::kCylindrical
                              : navigation::UnwrappedPanoramaGeometry::Vertical::kEquirectangular;
    }
    geometry.horizon_row_px = horizon_row;
    geometry.vertical_scale_px = vertical_scale;
    geometry.forward_column_px = forward_column;
    if (panoramas.size() < 2) throw std::invalid_argument("need at least two panoramas");
    std::vector<cv::Point2d> positions;
    for (const auto& p : panoramas) positions.push_back(p.position_m);
    std::cout << fmt::format("# {}: {} panoramas of {}x{} px", dataset, panoramas.size(), images[0].cols,
                             images[0].rows);
    if (render_seconds > 0) std::cout << fmt::format(", rendered in {:.1f} s CPU", render_seconds);
    std::cout << "\n\n";

    std::vector<Row> rows;
    std::ostringstream matched_timing;  // per matched row: CPU per home vector, matching included
    std::ostringstream pairs_csv;
    pairs_csv << "mode,filter,current,home,distance_m,matches,consensus,error_deg,fell_back\n";
    std::ostringstream timing;
    timing << "| detector | features / panorama | feature extraction, ms CPU / panorama | ALV + home vector, "
              "us CPU | home vector incl. features, ms CPU |\n"
           << "|---|---|---|---|---|\n";
    // Fig. 4.5: the field towards the best home (or --home) of one row, into --out.
    const auto WritePlot = [&](const Row& row, const std::vector<navigation::GridHomeVector>& vectors,
                               const std::string& suffix) {
      if (out_dir.empty()) return;
      int home = row.score.best_home;
      for (size_t i = 0; i < panoramas.size(); ++i) {
        if (!home_label.empty() && panoramas[i].label == home_label) home = static_cast<int>(i);
      }
      tools::FieldPlotInput plot;
      plot.world = world ? &*world : nullptr;
      plot.positions_m = positions;
      plot.vectors = vectors;
      plot.home = home;
      plot.title = fmt::format("{} - {} - {}: home {} ({}), mean error {:.1f} deg over all homes", dataset,
                               row.detector, row.filter, home, panoramas[home].label, row.score.mean_deg);
      std::filesystem::create_directories(out_dir);
      const std::filesystem::path png =
          std::filesystem::path(out_dir) / (FileSafe(fmt::format("{}_{}_{}", dataset, row.detector, suffix)) + ".png");
      if (!cv::imwrite(png.string(), tools::DrawHomeVectorField(plot))) {
        throw FileError(fmt::format("{}: cannot write", png.string()));
      }
    };
    for (const std::string& detector : detectors) {
      navigation::UnwrappedFeatureOptions feature_options;
      feature_options.detectors = detector;
      std::vector<navigation::PlaceSignature> signatures;
      const double start = CpuSeconds();
      for (const cv::Mat& image : images) {
        signatures.push_back(navigation::SignatureFromUnwrappedPanorama(image, geometry, feature_options));
      }
      const double feature_ms = 1000 * (CpuSeconds() - start) / images.size();
      double features = 0;
      for (const auto& s : signatures) features += s.size();
      features /= signatures.size();

      for (const std::string& filter_name : filters) {
        for (const double bin_deg : bin_degs) {
          navigation::AlvOptions alv_options;
          alv_options.filter = navigation::ParseElevationFilter(filter_name);
          alv_options.band_half_width_rad = band_deg * M_PI / 180;
          alv_options.bearing_bin_rad = bin_deg * M_PI / 180;
          std::vector<navigation::GridAlv> grid_alvs;
          for (size_t i = 0; i < panoramas.size(); ++i) {
            grid_alvs.push_back(
                {positions[i], panoramas[i].heading_rad, navigation::ComputeAlv(signatures[i], alv_options)});
          }
          const std::vector<navigation::GridHomeVector> vectors = navigation::HomeVectorsOnGrid(grid_alvs);
          std::string type = FilterLabel(alv_options.filter, band_deg);
          if (bin_deg > 0) type += fmt::format(", bins {:g}", bin_deg);
          Row row{dataset, type, DetectorLabel(detector),
                  navigation::ScoreHomingGrid(vectors, static_cast<int>(panoramas.size()))};
          rows.push_back(row);
          WritePlot(row, vectors, fmt::format("{}_bins{:g}", filter_name, bin_deg));
        }
      }

      std::vector<std::unique_ptr<navigation::IndexedPlace>> indexed;  // not movable
      navigation::PlaceMatchOptions match_options;
      match_options.max_distance_ratio = static_cast<float>(matched_ratio);
      if (!matched_modes.empty()) {
        for (const auto& s : signatures) indexed.push_back(std::make_unique<navigation::IndexedPlace>(s, match_options));
      }
      for (const std::string& filter_name : matched_modes.empty() ? std::vector<std::string>{} : filters) {
        for (const std::string& mode : matched_modes) {
          navigation::MatchedAlvOptions matched;
          matched.alv.filter = navigation::ParseElevationFilter(filter_name);
          matched.alv.band_half_width_rad = band_deg * M_PI / 180;
          matched.match = match_options;
          matched.correct_anisotropy = mode != "plain";
          matched.consensus_filter = mode == "consensus";
          matched.consensus_tolerance_rad = consensus_tolerance_deg * M_PI / 180;
          matched.max_bearing_change_rad = max_bearing_change_deg * M_PI / 180;
          matched.min_matches = matched_min_matches;
          navigation::AlvOptions fallback_options = matched.alv;
          fallback_options.filter = navigation::ParseElevationFilter(fallback_filter);
          fallback_options.bearing_bin_rad = 3 * M_PI / 180;
          std::vector<navigation::GridAlv> fallback_grid;
          for (size_t i = 0; i < panoramas.size(); ++i) {
            fallback_grid.push_back({positions[i], panoramas[i].heading_rad,
                                     navigation::ComputeAlv(signatures[i], fallback_options)});
          }
          const std::vector<navigation::GridHomeVector> fallback = navigation::HomeVectorsOnGrid(fallback_grid);
          size_t pair = 0;
          int fell_back = 0;
          std::vector<navigation::GridHomeVector> vectors;
          const double matched_start = CpuSeconds();
          for (size_t home = 0; home < panoramas.size(); ++home) {
            for (size_t current = 0; current < panoramas.size(); ++current) {
              if (current == home) continue;
              navigation::GridHomeVector vector;
              vector.current = static_cast<int>(current);
              vector.home = static_cast<int>(home);
              const cv::Point2d to_home = positions[home] - positions[current];
              vector.true_rad = std::atan2(to_home.y, to_home.x);
              const navigation::MatchedHomeVector h = navigation::ComputeMatchedHomeVector(
                  *indexed[current], *indexed[home], panoramas[current].heading_rad - panoramas[home].heading_rad,
                  matched);
              // HomeVectorsOnGrid runs the same home-major order.
              const navigation::GridHomeVector& other = fallback[pair++];
              if (h.valid) {
                vector.estimated_rad =
                    navigation::WrapAngle(h.vector.direction_rad() + panoramas[current].heading_rad);
                vector.error_rad = navigation::AngularErrorRad(vector.estimated_rad, vector.true_rad);
              } else {
                ++fell_back;
                vector = other;
              }
              if (!pairs_out.empty()) {
                pairs_csv << fmt::format("{},{},{},{},{:.3f},{},{},{:.2f},{}\n", mode, filter_name, current, home,
                                         cv::norm(to_home), h.matches, h.consensus, vector.error_rad * 180 / M_PI,
                                         h.valid ? 0 : 1);
              }
              vectors.push_back(vector);
            }
          }
          const double matched_ms = 1e3 * (CpuSeconds() - matched_start) / std::max<size_t>(1, vectors.size());
          std::string type = FilterLabel(matched.alv.filter, band_deg) + ", matched";
          if (matched.correct_anisotropy) type += ", M^-1";
          if (matched.consensus_filter) type += fmt::format(", consensus {:g}", consensus_tolerance_deg);
          type += fmt::format(" ({:.0f}% fell back)", 100.0 * fell_back / std::max<size_t>(1, vectors.size()));
          rows.push_back({dataset, type, DetectorLabel(detector),
                          navigation::ScoreHomingGrid(vectors, static_cast<int>(panoramas.size()))});
          WritePlot(rows.back(), vectors, fmt::format("{}_matched_{}", filter_name, mode));
          matched_timing << fmt::format("| {} | {} | {:.2f} |\n", DetectorLabel(detector), type, matched_ms);
        }
      }

      // Time per home vector without features: the current ALV from its signature plus eq. 4.3
      // against a stored home ALV; repeated over all pairs until about 0.2 s have passed.
      navigation::AlvOptions alv_options;
      std::vector<navigation::HomeAlv> homes;
      for (size_t i = 0; i < signatures.size(); ++i) {
        homes.push_back(navigation::MakeHomeAlv(signatures[i], panoramas[i].heading_rad, alv_options));
      }
      long count = 0;
      double sink = 0;
      const double alv_start = CpuSeconds();
      while (CpuSeconds() - alv_start < 0.2) {
        for (size_t i = 0; i < signatures.size(); ++i) {
          const navigation::AverageLandmarkVector current =
              navigation::ComputeAlv(signatures[i], alv_options);
          const navigation::HomeVector vector = navigation::ComputeHomeVector(
              current, homes[(i + 1) % homes.size()],
              {navigation::AlignmentSource::kHeading, panoramas[i].heading_rad});
          sink += vector.robot_frame[0];
          ++count;
        }
      }
      const double alv_us = 1e6 * (CpuSeconds() - alv_start) / count;
      volatile double keep = sink;  // the loop's result is used, so it is not optimized away
      (void)keep;
      timing << fmt::format("| {} | {:.0f} | {:.1f} | {:.2f} | {:.1f} |\n", DetectorLabel(detector), features,
                            feature_ms, alv_us, feature_ms + alv_us / 1000);
    }

    std::cout << "| dataset | type | detector | mean | median | std.dev. | score | <= 90 deg | <= 10 deg | "
                 "bh | n |\n"
              << "|---|---|---|---|---|---|---|---|---|---|---|\n";
    std::stable_sort(rows.begin(), rows.end(),
                     [](const Row& a, const Row& b) { return a.score.score > b.score.score; });
    for (const Row& row : rows) {
      const auto& s = row.score;
      std::cout << fmt::format(
          "| {} | {} | {} | {:.2f} | {:.2f} | {:.2f} | {:.4f} | {:.1f}% | {:.1f}% | {} ({}) | {} |\n",
          row.dataset, row.filter, row.detector, s.mean_deg, s.median_deg, s.std_deg, s.score,
          100 * s.below_90, 100 * s.below_10, s.best_home, panoramas[s.best_home].label, s.panoramas);
      if (s.invalid_pairs > 0)
        std::cout << fmt::format("|   | ({} pairs without features counted as 90 deg) |\n", s.invalid_pairs);
    }
    std::cout << "\n" << timing.str();
    if (!matched_timing.str().empty()) {
      std::cout << "\n| detector | matched ALV | home vector, ms CPU (descriptor matching included, features "
                   "given) |\n|---|---|---|\n"
                << matched_timing.str();
    }
    if (!pairs_out.empty()) WriteFileAtomically(pairs_out, pairs_csv.str());
    return 0;
  });
}
