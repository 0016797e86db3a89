// evaluate_localization: global localization on the topological map, measured as in thesis
// ch. 3.3-3.4, printed as markdown tables (docs/localization.md).
//   evaluate_localization sim [--cache DIR] [--tables main,table31,single] [--worlds-dir config/worlds]
//     One map node per room of the shipped worlds (plus config/worlds/apartment.toml, which no
//     parameter was tuned on); query panoramas every 20 cm along straight lines leading away from
//     the node, each at a random heading. Prints % correct against distance, the Table 3.1
//     analogue (detector combination x 8-point / 4-point / 4-point + reciprocal), vocabulary-tree
//     re-ranking top-1 / top-5, yaw error, confidence precision-recall, single-image mode, times.
//   evaluate_localization images --map DIR --queries DIR --truth FILE.csv [--fov-deg 45]
//     Single images (thesis 3.4.2) against single images: top-1, recall@5, recall at 100% precision.
// Exit: 0 done, 1 failure, 2 usage.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "drivers/sim/renderer.h"
#include "drivers/sim/world_file.h"
#include "navigation/localization.h"
#include "perception/features/detect_features.h"
#include "tools/evaluate_localization/image_folders.h"
#include "tools/evaluate_localization/localization_report.h"
#include "tools/evaluate_localization/sim_panoramas.h"

namespace {

using namespace robotd;
using namespace robotd::tools::evaluate_localization;

// A straight line of query panoramas leading away from a map node (thesis 3.3.1).
struct SequenceSpec {
  std::string name;
  std::string world;  // file in the worlds folder
  std::string node;   // spot that is the map node (first panorama of the sequence)
  double direction_deg = 0;
  bool tuned_on = false;  // the world the defaults were looked at on (multi_room)
};

// 13 sequences over 5 worlds. square_room is left out: it is the office of multi_room (same
// walls and pictures), so its node would be a duplicate of the office node.
const std::vector<SequenceSpec> kSequences = {
    {"office", "multi_room.toml", "office", 0, true},
    {"lab-north", "multi_room.toml", "lab", 90, true},
    {"lab-west", "multi_room.toml", "lab", 180, true},
    {"kitchen", "multi_room.toml", "kitchen", 90, true},
    {"library", "multi_room.toml", "library", 0, true},
    {"corridor-mr", "multi_room.toml", "corridor_mid", 180, true},
    {"lab2-north", "lab.toml", "center_west", 90, false},
    {"lab2-east", "lab.toml", "center_west", 0, false},
    {"corridor-east", "corridor.toml", "c5", 0, false},
    {"corridor-west", "corridor.toml", "c5", 180, false},
    {"apt-living", "apartment.toml", "living", 180, false},
    {"apt-living-s", "apartment.toml", "living", -90, false},
    {"apt-bedroom", "apartment.toml", "bedroom", -90, false},
};

struct Panorama {
  int sequence = -1;  // -1 for a map node
  int node = -1;      // the right node
  double distance_m = 0;
  double true_yaw_rad = 0;
  navigation::PlaceSignature signature;
};

struct Dataset {
  std::vector<navigation::MapPlace> nodes;
  std::vector<Panorama> queries;
};

// part / parts: only every parts-th panorama is rendered (to fill the cache from several
// processes); the dataset is then incomplete and only good for that.
Dataset BuildDataset(const std::filesystem::path& worlds_dir, const std::filesystem::path& cache,
                     const PanoramaRendering& rendering, double max_length_m, double step_m, int part = 0,
                     int parts = 1) {
  int counter = 0;
  auto mine = [&]() { return counter++ % parts == part; };
  Dataset data;
  std::map<std::string, drivers::sim::World> worlds;
  std::map<std::string, int> node_index;
  std::mt19937_64 random(2026);
  std::uniform_real_distribution<double> heading(-M_PI, M_PI);
  const auto start = std::chrono::steady_clock::now();
  for (size_t s = 0; s < kSequences.size(); ++s) {
    const SequenceSpec& spec = kSequences[s];
    if (!worlds.count(spec.world))
      worlds.emplace(spec.world, drivers::sim::LoadWorld(worlds_dir / spec.world));
    const drivers::sim::World& world = worlds.at(spec.world);
    const drivers::sim::Spot* spot = world.FindSpot(spec.node);
    if (!spot) throw std::runtime_error(spec.world + " has no spot " + spec.node);
    const std::string key = spec.world + ":" + spec.node;
    const std::string world_key = std::filesystem::path(spec.world).stem().string();
    if (!node_index.count(key)) {
      node_index[key] = static_cast<int>(data.nodes.size());
      data.nodes.push_back({key, {}});
      if (mine()) {
        data.nodes.back().signature = SimPanorama(world, world_key, spot->pose.x_m, spot->pose.y_m,
                                                  spot->pose.theta_rad, rendering, cache);
      }
    }
    const int node = node_index[key];
    const double direction = spec.direction_deg * M_PI / 180;
    // Stop 0.45 m before the first obstacle at the base's height (the robot's radius plus margin).
    const double free_m = drivers::sim::DistanceAlongRay(world, {spot->pose.x_m, spot->pose.y_m, 0.3},
                                                         {std::cos(direction), std::sin(direction), 0});
    const double length = std::min(max_length_m, free_m - 0.45);
    int count = 0;
    for (int k = 1; k * step_m <= length + 1e-9; ++k, ++count) {
      Panorama p;
      p.sequence = static_cast<int>(s);
      p.node = node;
      p.distance_m = k * step_m;
      p.true_yaw_rad = heading(random);
      const double x = spot->pose.x_m + p.distance_m * std::cos(direction);
      const double y = spot->pose.y_m + p.distance_m * std::sin(direction);
      if (mine()) {
        p.signature =
            SimPanorama(world, world_key, x, y, navigation::WrapAngle(spot->pose.theta_rad + p.true_yaw_rad),
                        rendering, cache);
      }
      data.queries.push_back(std::move(p));
    }
    std::fprintf(stderr, "sequence %-14s %2d panoramas up to %.1f m (%.0f s so far)\n", spec.name.c_str(),
                 count, count * step_m,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return data;
}

struct RunResult {
  std::vector<QueryOutcome> outcomes;
  std::vector<navigation::LocalizationResult> results;
};

RunResult Run(const Dataset& data, const navigation::Localizer& localizer,
              const std::vector<Panorama>& queries) {
  RunResult run;
  for (const Panorama& q : queries) {
    navigation::LocalizationResult r = localizer.Localize(q.signature);
    QueryOutcome o;
    o.sequence = q.sequence;
    o.distance_m = q.distance_m;
    o.correct = r.localized && r.node == q.node;
    o.confidence = r.confidence;
    if (o.correct) o.yaw_error_rad = std::abs(navigation::WrapAngle(r.yaw_rad - q.true_yaw_rad));
    for (size_t i = 0; i < r.ranking.size(); ++i) {
      if (r.ranking[i] == q.node) o.truth_rank = static_cast<int>(i);
    }
    run.outcomes.push_back(o);
    run.results.push_back(std::move(r));
  }
  (void)data;
  return run;
}

void PrintDistanceTable(const std::vector<std::pair<std::string, const RunResult*>>& runs) {
  const double edges[] = {0, 1, 2, 3, 4, 1e9};
  std::printf("| distance to the node |");
  for (const auto& [name, run] : runs) std::printf(" %s |", name.c_str());
  std::printf(" queries |\n|---|");
  for (size_t i = 0; i <= runs.size(); ++i) std::printf("---|");
  std::printf("\n");
  for (int b = 0; b < 5; ++b) {
    int n = 0;
    std::vector<int> correct(runs.size(), 0);
    for (size_t r = 0; r < runs.size(); ++r) {
      for (const auto& o : runs[r].second->outcomes) {
        if (o.distance_m > edges[b] + 1e-9 && o.distance_m <= edges[b + 1] + 1e-9) {
          correct[r] += o.correct;
          if (r == 0) ++n;
        }
      }
    }
    if (n == 0) continue;
    if (b < 4) {
      std::printf("| %.0f-%.0f m |", edges[b], edges[b + 1]);
    } else {
      std::printf("| > 4 m |");
    }
    for (int c : correct) std::printf(" %s |", Percent(static_cast<double>(c) / n).c_str());
    std::printf(" %d |\n", n);
  }
  std::printf("| all |");
  size_t total = 0;
  for (const auto& [name, run] : runs) {
    int c = 0;
    for (const auto& o : run->outcomes) c += o.correct;
    total = run->outcomes.size();
    std::printf(" %s |", Percent(static_cast<double>(c) / static_cast<double>(run->outcomes.size())).c_str());
  }
  std::printf(" %zu |\n\n", total);
}

void PrintPerSequence(const Dataset& data, const RunResult& run) {
  std::printf("| sequence | world | node | panoramas | correct | tuned on |\n|---|---|---|---|---|---|\n");
  for (size_t s = 0; s < kSequences.size(); ++s) {
    int n = 0, c = 0;
    for (const auto& o : run.outcomes) {
      if (o.sequence != static_cast<int>(s)) continue;
      ++n;
      c += o.correct;
    }
    std::printf("| %s | %s | %s | %d | %s | %s |\n", kSequences[s].name.c_str(), kSequences[s].world.c_str(),
                kSequences[s].node.c_str(), n, n ? Percent(static_cast<double>(c) / n).c_str() : "-",
                kSequences[s].tuned_on ? "yes" : "no");
  }
  std::printf("\n");
  (void)data;
}

void PrintMain(const Dataset& data, const navigation::LocalizerOptions& base, int top_k) {
  navigation::LocalizerOptions exhaustive_options = base;
  exhaustive_options.mode = navigation::VerificationMode::kExhaustive;
  navigation::Localizer exhaustive(data.nodes, nullptr, exhaustive_options);
  const auto train_start = std::chrono::steady_clock::now();
  exhaustive.RebuildVocabulary();
  const double train_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - train_start).count();
  navigation::LocalizerOptions topk_options = base;
  topk_options.top_k = top_k;
  const navigation::Localizer reranked(data.nodes, exhaustive.vocabulary(), topk_options);
  navigation::LocalizerOptions anytime_options = base;
  anytime_options.mode = navigation::VerificationMode::kAnyTime;
  const navigation::Localizer anytime(data.nodes, exhaustive.vocabulary(), anytime_options);

  const RunResult ex = Run(data, exhaustive, data.queries);
  const RunResult rr = Run(data, reranked, data.queries);
  const RunResult at = Run(data, anytime, data.queries);

  std::printf("## Localization, %s, 4-point + reciprocal (%zu nodes, %zu query panoramas)\n\n",
              base.detectors.c_str(), data.nodes.size(), data.queries.size());
  char topk_name[64];
  std::snprintf(topk_name, sizeof topk_name, "VT top-%d", top_k);
  PrintDistanceTable({{"exhaustive", &ex}, {topk_name, &rr}, {"any-time", &at}});
  std::printf("Exhaustive, per sequence:\n\n");
  PrintPerSequence(data, ex);

  // Re-ranking quality (thesis Fig. 3.4: 62% top-1, 85% top-5).
  int top1 = 0, top5 = 0;
  std::vector<int> histogram(6, 0);
  for (const auto& o : rr.outcomes) {
    top1 += o.truth_rank == 0;
    top5 += o.truth_rank >= 0 && o.truth_rank < 5;
    histogram[static_cast<size_t>(std::min(5, std::max(0, o.truth_rank)))]++;
  }
  const double n = static_cast<double>(rr.outcomes.size());
  std::printf(
      "Vocabulary-tree re-ranking (tree %dx%d trained on the %zu map nodes in %.1f s): right node first %s, "
      "in the top 5 %s (thesis: 62%% / 85%%); positions 1..5, >5: ",
      base.vocabulary.shape.branch_factor, base.vocabulary.shape.depth, data.nodes.size(), train_s,
      Percent(top1 / n).c_str(), Percent(top5 / n).c_str());
  for (int h : histogram) std::printf("%d ", h);
  std::printf("\n\n");

  // Yaw (visual compass) and translation direction on correct answers within 2 m.
  std::vector<double> yaw_errors, yaw_errors_all;
  for (const auto& o : ex.outcomes) {
    if (o.yaw_error_rad < 0) continue;
    yaw_errors_all.push_back(o.yaw_error_rad * 180 / M_PI);
    if (o.distance_m <= 2 + 1e-9) yaw_errors.push_back(o.yaw_error_rad * 180 / M_PI);
  }
  std::printf(
      "Yaw error (degrees) of correct answers within 2 m: median %.2f, 90th percentile %.2f, max %.2f (%zu "
      "queries); all distances: median %.2f, 90th percentile %.2f (%zu)\n\n",
      Median(yaw_errors), Percentile(yaw_errors, 0.9), Percentile(yaw_errors, 1.0), yaw_errors.size(),
      Median(yaw_errors_all), Percentile(yaw_errors_all, 0.9), yaw_errors_all.size());

  // Confidence.
  for (const auto& [name, run] :
       {std::pair<std::string, const RunResult*>{"exhaustive", &ex}, {topk_name, &rr}}) {
    const PrecisionRecall pr = ConfidencePrecisionRecall(run->outcomes);
    std::vector<double> right, wrong;
    for (const auto& o : run->outcomes) (o.correct ? right : wrong).push_back(o.confidence);
    std::printf(
        "Confidence (%s): right answers median %.2f (10th pct %.2f), wrong answers median %.2f (90th pct "
        "%.2f, %zu wrong); recall at 100%% precision %s (confidence >= %.3f), average precision %.3f\n\n",
        name.c_str(), Median(right), Percentile(right, 0.1), Median(wrong), Percentile(wrong, 0.9),
        wrong.size(), Percent(pr.recall_at_full_precision).c_str(), pr.threshold_at_full_precision,
        pr.average_precision);
  }

  // Times per stage (wall, this machine; see the load printed by the caller).
  auto times = [](const RunResult& run) {
    double rerank = 0, match = 0, verify = 0, total = 0, verified = 0;
    for (const auto& r : run.results) {
      rerank += r.timings.reranking_s;
      match += r.timings.matching_s;
      verify += r.timings.verification_s;
      total += r.timings.total_s;
      verified += static_cast<double>(r.verified.size());
    }
    const double q = static_cast<double>(run.results.size());
    std::printf("| %.1f | %.2f | %.2f | %.2f | %.1f | %.1f |\n", verified / q, 1000 * rerank / q,
                1000 * match / std::max(1.0, verified), 1000 * verify / std::max(1.0, verified),
                1000 * total / q, 1000 * (match + verify) / std::max(1.0, verified));
  };
  std::printf(
      "| mode | nodes verified | re-ranking ms | matching ms/node | RANSAC ms/node | total ms/query | "
      "matching+verification ms/node |\n|---|---|---|---|---|---|---|\n");
  std::printf("| exhaustive ");
  times(ex);
  std::printf("| %s ", topk_name);
  times(rr);
  std::printf("| any-time ");
  times(at);
  double features = 0;
  for (const auto& node : data.nodes) features += static_cast<double>(node.signature.size());
  std::printf(
      "\nMemory per node: %.0f kB (%.0f features per node on average, all detectors; matching structures of "
      "the selected ones plus the vocabulary's share)\n\n",
      reranked.MemoryBytesPerNode() / 1024, features / static_cast<double>(data.nodes.size()));
}

void PrintTable31(const Dataset& data, const navigation::LocalizerOptions& base, int stride) {
  std::vector<Panorama> queries;
  for (size_t i = 0; i < data.queries.size(); i += static_cast<size_t>(stride))
    queries.push_back(data.queries[i]);
  const std::vector<std::string> combinations = {"HA", "HE", "M", "HA+HE", "M+HE", "M+HA", "M+HA+HE"};
  std::printf(
      "## Table 3.1 analogue: %% correctly localized panoramas, mean and std over %zu sequences "
      "(exhaustive verification, SIFT descriptor; GLOH not implemented; every %d. query panorama: %zu)\n\n",
      kSequences.size(), stride, queries.size());
  std::printf(
      "| combination | 8-point mean | std | 4-point mean | std | 4-point + reciprocal mean | std |\n"
      "|---|---|---|---|---|---|---|\n");
  for (const std::string& combination : combinations) {
    std::printf("| %s+S |", combination.c_str());
    for (int method = 0; method < 3; ++method) {
      navigation::LocalizerOptions options = base;
      options.detectors = combination;
      options.mode = navigation::VerificationMode::kExhaustive;
      options.matching.reciprocal = method == 2;
      options.matching.ransac.solver = method == 0 ? navigation::EssentialSolver::kEightPoint
                                                   : navigation::EssentialSolver::kPlanarFourPoint;
      if (method == 0)
        options.matching.ransac.max_iterations = 2000;  // 8-point samples are all-inlier less often
      const navigation::Localizer localizer(data.nodes, nullptr, options);
      const RunResult run = Run(data, localizer, queries);
      const MeanStd ms = CorrectOverSequences(run.outcomes, static_cast<int>(kSequences.size()));
      std::printf(" %s | %s |", Percent(ms.mean).c_str(), Percent(ms.std).c_str());
      std::fflush(stdout);
    }
    std::printf("\n");
  }
  std::printf("\n");
}

void PrintSingleImage(const Dataset& data, const navigation::LocalizerOptions& base, int repetitions) {
  // Thesis 3.4.2: a random 45-degree area of each test panorama with at least 100 features,
  // matched against the panorama nodes; repeated.
  std::mt19937_64 random(45);
  std::uniform_real_distribution<double> start(-M_PI, M_PI);
  std::vector<Panorama> views;
  for (int rep = 0; rep < repetitions; ++rep) {
    for (const Panorama& q : data.queries) {
      Panorama v = q;
      for (int attempt = 0; attempt < 50; ++attempt) {
        v.signature = navigation::SelectSector(q.signature, start(random), M_PI / 4);
        if (v.signature.size() >= 100) break;
      }
      views.push_back(std::move(v));
    }
  }
  navigation::LocalizerOptions options = base;
  options.mode = navigation::VerificationMode::kExhaustive;
  const navigation::Localizer localizer(data.nodes, nullptr, options);
  const RunResult run = Run(data, localizer, views);
  int correct = 0;
  double match_s = 0, query_features = 0;
  std::vector<double> yaw_errors;
  for (size_t i = 0; i < run.outcomes.size(); ++i) {
    correct += run.outcomes[i].correct;
    match_s += run.results[i].timings.matching_s + run.results[i].timings.verification_s;
    query_features += static_cast<double>(views[i].signature.size());
    if (run.outcomes[i].yaw_error_rad >= 0 && run.outcomes[i].distance_m <= 2 + 1e-9)
      yaw_errors.push_back(run.outcomes[i].yaw_error_rad * 180 / M_PI);
  }
  const double n = static_cast<double>(run.outcomes.size());
  const PrecisionRecall pr = ConfidencePrecisionRecall(run.outcomes);
  std::printf("## Single-image mode (45-degree views, %d repetitions x %zu panoramas, %s, exhaustive)\n\n",
              repetitions, data.queries.size(), base.detectors.c_str());
  std::printf(
      "Correct %s (thesis: 73%% with M+HA+GLOH); %.0f features per view; matching + verification %.1f ms per "
      "node; yaw error within 2 m median %.2f degrees; recall at 100%% precision %s\n\n",
      Percent(correct / n).c_str(), query_features / n,
      1000 * match_s / n / static_cast<double>(data.nodes.size()), Median(yaw_errors),
      Percent(pr.recall_at_full_precision).c_str());
  PrintDistanceTable({{"single image", &run}});
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Evaluate global localization on the topological map (thesis ch. 3 tables)"};
  app.require_subcommand(1);
  auto* sim = app.add_subcommand("sim", "The thesis protocol on the simulated worlds");
  std::string worlds_dir = "config/worlds", cache_dir = "build/localization_cache";
  std::string tables = "main,table31,single";
  std::string detectors = "M+HA+HE";
  double max_length_m = 4.0, step_m = 0.2;
  int top_k = 5, repetitions = 3, stride = 1;
  PanoramaRendering rendering;
  sim->add_option("--worlds-dir", worlds_dir, "Folder of the world files");
  sim->add_option("--cache", cache_dir, "Folder for the rendered panoramas' signatures ('' = none)");
  sim->add_option("--tables", tables, "Comma-separated: main, table31, single");
  sim->add_option("--detectors", detectors, "Detector combination of the main and single-image tables");
  sim->add_option("--max-length", max_length_m, "Longest sequence, metres");
  sim->add_option("--step", step_m, "Distance between query panoramas, metres");
  sim->add_option("--top-k", top_k, "Nodes verified after re-ranking");
  sim->add_option("--table31-stride", stride, "Use every n-th query panorama for Table 3.1")
      ->check(CLI::PositiveNumber);
  sim->add_option("--repetitions", repetitions, "Single-image repetitions (thesis: 10)");
  std::string prepare;
  sim->add_option("--prepare", prepare, "K/N: only render and cache every N-th panorama (from K), then exit");
  sim->add_option("--width", rendering.width_px, "Shot width, pixels (45-degree field of view)");
  sim->add_option("--height", rendering.height_px, "Shot height, pixels");
  auto* images = app.add_subcommand("images", "Folders of real images with a ground-truth CSV");
  ImageFolderOptions folder_options;
  images->add_option("--map", folder_options.map_dir, "Folder of map images, one node each")->required();
  images->add_option("--queries", folder_options.query_dir, "Folder of query images")->required();
  images->add_option("--truth", folder_options.truth_csv, "CSV: query file, acceptable map file(s)")
      ->required();
  images->add_option("--fov-deg", folder_options.horizontal_fov_deg,
                     "Horizontal field of view of the images");
  images->add_option("--detectors", folder_options.detectors, "Detector combination");
  CLI11_PARSE(app, argc, argv);

  try {
    if (images->parsed()) return EvaluateImageFolders(folder_options);
    rendering.height_px = rendering.height_px > 0 ? rendering.height_px : 240;
    std::set<std::string> wanted;
    std::stringstream list(tables);
    for (std::string t; std::getline(list, t, ',');) wanted.insert(t);
    if (!prepare.empty()) {
      int part = 0, parts = 1;
      if (std::sscanf(prepare.c_str(), "%d/%d", &part, &parts) != 2 || parts < 1 || part < 0 ||
          part >= parts) {
        std::cerr << "evaluate_localization: --prepare wants K/N with 0 <= K < N\n";
        return 2;
      }
      BuildDataset(worlds_dir, cache_dir, rendering, max_length_m, step_m, part, parts);
      return 0;
    }
    const Dataset data = BuildDataset(worlds_dir, cache_dir, rendering, max_length_m, step_m);
    navigation::LocalizerOptions base;
    base.detectors = detectors;
    std::printf(
        "%zu map nodes, %zu query panoramas in %zu sequences; shots %dx%d, %d per panorama; tuned on "
        "multi_room only\n\n",
        data.nodes.size(), data.queries.size(), kSequences.size(), rendering.width_px, rendering.height_px,
        rendering.shots);
    if (wanted.count("main")) PrintMain(data, base, top_k);
    if (wanted.count("single")) PrintSingleImage(data, base, repetitions);
    if (wanted.count("table31")) PrintTable31(data, base, stride);
  } catch (const std::exception& e) {
    std::cerr << "evaluate_localization: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
