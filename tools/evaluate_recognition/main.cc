// evaluate_recognition: runs an object recognizer over an annotated sequence (e.g. one written by
// make_sequence) and prints the thesis' tables (recall / precision / F per object, category,
// image condition and overall; time per frame by stage).
//   evaluate_recognition --sequence out/seq1/sequence.json --preset config4
//   evaluate_recognition --sequence out/seq1/sequence.json --method vt --windows sliding
//       --background-sequence out/seq2/sequence.json  (one command line)
// Recognizers are registered by name in MakeRecognizers() and implement perception::FrameRecognizer:
// "sift" (ch. 5) and "vt" (the vocabulary tree of ch. 6, trained from the sequence's model images
// plus background windows of a separate training sequence). Exit: 0 done, 1 failure, 2 usage.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>

#include "core/atomic_file.h"
#include "core/heap_settings.h"
#include "core/tool_main.h"
#include "perception/evaluation/detections_json.h"
#include "perception/evaluation/recognition_evaluation.h"
#include "perception/evaluation/sequence_models.h"
#include "perception/sift_recognition/blurred_model_views.h"
#include "perception/sift_recognition/sift_frame_recognizer.h"
#include "perception/sift_recognition/sift_presets.h"
#include "perception/vocabulary_tree/vocabulary_recognizer_training.h"
#include "perception/vocabulary_tree/vocabulary_tree_frame_recognizer.h"

namespace {

using namespace robotd::perception;

struct ToolOptions {
  std::string preset = "default";
  std::string database_file;       // load instead of training from the sequence's model images
  std::string save_database_file;  // write the trained database
  bool exact_matching = false;
  // Overrides of the preset, for parameter sweeps like thesis 5.2 (negative / unset = preset's).
  float distance_ratio = -1;
  int min_matches = -1;
  bool no_nms = false;
  bool ransac = false;
  bool no_ransac = false;
  bool no_heuristics = false;
  bool no_homography = false;
  bool no_guided = false;
  bool every_match_counts = false;
  bool position_only = false;
  bool fixed_thresholds = false;
  std::vector<double> blurred_views;  // motion blur lengths of extra model views, model pixels
  // Vocabulary tree (--method vt).
  std::string windows = "floodcanny";
  bool no_ratio_filter = false;
  bool uint8 = false;
  std::string detectors = "D";
  double first_octave_scale = 2;     // DoG first octave of the training; frames follow the tree
  int branch_factor = 9, depth = 4;  // thesis 6.2.1
  int neighbors = 5;
  double delta = 0.8;
  int min_features = 10;
  std::vector<int> window_sides;  // min, max (sliding windows); empty = thesis' 140-220
  int window_step = 20;
  double nms_overlap = 0.5;
  std::vector<double> canny;        // low, high (floodcanny); empty = FloodCannyOptions' default
  double flood_blur = -1;           // floodcanny Gaussian sigma; negative = default
  std::string background_sequence;  // frames whose non-object windows become background documents
  size_t background_frames = 60;    // at most this many of its frames, evenly spread (0 = all)
  std::vector<int> model_sides;     // empty = the training default
  std::vector<double> model_squeezes;
  std::string tree_file, save_tree_file;
  uint64_t seed = 1;
};

std::string Shortest(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void PrintWarnings(const std::vector<std::string>& warnings) {
  for (const std::string& warning : warnings) std::cerr << "evaluate_recognition: " << warning << "\n";
}

std::unique_ptr<FrameRecognizer> MakeSift(const AnnotatedSequence& sequence, const ToolOptions& tool) {
  SiftRecognizerOptions options = SiftRecognitionPreset(tool.preset);
  if (tool.exact_matching) options.search.kind = NeighborSearchKind::kExact;
  if (tool.distance_ratio >= 0) options.distance_ratio = tool.distance_ratio;
  if (tool.min_matches >= 0) options.min_matches = tool.min_matches;
  if (tool.no_nms) options.hough.non_maxima_suppression = false;
  if (tool.ransac) options.use_ransac = true;
  if (tool.no_ransac) options.use_ransac = false;
  if (tool.no_heuristics) options.use_heuristics = false;
  if (tool.no_homography) options.homography.enabled = false;
  if (tool.no_guided) options.guided.enabled = false;
  if (tool.every_match_counts) options.distinct_location_fraction = 0;
  if (tool.position_only) options.max_orientation_error_rad = 0;
  if (tool.fixed_thresholds) options.frame_adaptation.enabled = false;
  BlurredViewOptions blurred;
  blurred.lengths_px = tool.blurred_views;
  std::vector<std::string> warnings;
  auto database = std::make_shared<SiftObjectDatabase>(
      tool.database_file.empty()
          ? TrainSiftDatabaseFromSequence(sequence, options.detectors, blurred, warnings)
          : SiftObjectDatabase::Load(tool.database_file));
  PrintWarnings(warnings);
  if (!tool.save_database_file.empty()) database->Save(tool.save_database_file);
  std::cerr << "database: " << database->objects().size() << " objects, " << database->FeatureCount()
            << " features (" << database->detectors() << ")\n";
  std::string name = "sift:" + tool.preset;
  if (tool.distance_ratio >= 0) name += " ratio " + std::to_string(tool.distance_ratio).substr(0, 4);
  if (tool.min_matches >= 0) name += " min " + std::to_string(tool.min_matches);
  if (tool.no_nms) name += " no-NMS";
  if (tool.ransac) name += " +RANSAC";
  if (tool.no_ransac) name += " no-RANSAC";
  if (tool.no_heuristics) name += " no-heuristics";
  if (tool.no_homography) name += " affine-only";
  if (tool.no_guided) name += " unguided";
  if (tool.every_match_counts) name += " every-match-counts";
  if (tool.position_only) name += " position-only";
  if (tool.fixed_thresholds) name += " fixed-thresholds";
  for (double length : tool.blurred_views) name += " blur-view " + Shortest(length);
  return std::make_unique<SiftFrameRecognizer>(SiftRecognizer(database, options), name);
}

std::unique_ptr<FrameRecognizer> MakeVocabularyTree(const AnnotatedSequence& sequence,
                                                    const ToolOptions& tool) {
  VocabularyTreeRecognizerOptions options;
  options.detectors = tool.detectors;
  options.detector.windows =
      tool.windows == "sliding" ? WindowSource::kSlidingWindows : WindowSource::kFloodCanny;
  if (!tool.window_sides.empty()) {
    options.detector.sliding.min_side_px = tool.window_sides[0];
    options.detector.sliding.max_side_px = tool.window_sides[1];
  }
  options.detector.sliding.step_px = tool.window_step;
  if (!tool.canny.empty()) {
    options.detector.floodcanny.canny_low = tool.canny[0];
    options.detector.floodcanny.canny_high = tool.canny[1];
  }
  if (tool.flood_blur >= 0) options.detector.floodcanny.blur_sigma_px = tool.flood_blur;
  options.detector.min_features_per_window = tool.min_features;
  options.detector.knn.neighbors = tool.neighbors;
  options.detector.use_ratio_filter = !tool.no_ratio_filter;
  options.detector.ratio_delta = tool.delta;
  options.non_maxima_suppression = !tool.no_nms;
  options.nms_max_overlap = tool.nms_overlap;
  const VocabularyDatabaseOptions database_options{
      SignatureWords::kAllNodes, SignatureNorm::kL1,
      tool.uint8 ? SignatureStorage::kUint8 : SignatureStorage::kFloat32};

  std::shared_ptr<const VocabularyDatabase> database;
  if (!tool.database_file.empty()) {
    auto tree = std::make_shared<const VocabularyTree>(VocabularyTree::Read(tool.tree_file));
    VocabularyDatabase loaded = VocabularyDatabase::Read(tool.database_file, tree);
    if (loaded.options().storage != database_options.storage ||
        loaded.options().norm != database_options.norm)
      loaded = loaded.Reindexed({loaded.options().words, database_options.norm, database_options.storage});
    database = std::make_shared<const VocabularyDatabase>(std::move(loaded));
    std::cerr << "loaded " << tool.tree_file << " (" << tree->leaf_count() << " leaves) and "
              << tool.database_file << " (" << database->document_count() << " documents)\n";
  } else {
    VocabularyRecognizerTrainingOptions training;
    training.detectors = tool.detectors;
    training.features.dog.first_octave_scale = tool.first_octave_scale;
    training.tree.shape = {tool.branch_factor, tool.depth};
    training.tree.seed = tool.seed;
    training.seed = tool.seed;
    training.database = database_options;
    if (!tool.model_sides.empty()) training.model_sides_px = tool.model_sides;
    if (!tool.model_squeezes.empty()) training.model_squeezes = tool.model_squeezes;
    std::vector<BackgroundImage> backgrounds;
    if (!tool.background_sequence.empty()) {
      backgrounds =
          BackgroundImagesOf(ReadAnnotatedSequence(tool.background_sequence), tool.background_frames);
    } else {
      std::cerr << "evaluate_recognition: no --background-sequence: no background documents (every window "
                   "is classified as some object)\n";
    }
    std::vector<std::string> warnings;
    const TrainedVocabularyRecognizer trained =
        TrainVocabularyRecognizer(ModelImagesOf(sequence, warnings), backgrounds, training);
    PrintWarnings(warnings);
    const VocabularyRecognizerTrainingReport& report = trained.report;
    for (const std::string& label : report.untrained_labels)
      std::cerr << "evaluate_recognition: object \"" << label << "\" not trained: no model image has "
                << training.min_features_per_document << " features\n";
    std::cerr << "vocabulary tree: " << report.model_documents << " model documents, "
              << report.background_documents << " background documents from " << backgrounds.size()
              << " frames; " << report.descriptors << " descriptors (" << tool.detectors << "), "
              << tool.branch_factor << " x " << tool.depth << " tree with " << report.leaves
              << " leaves; features " << static_cast<int>(report.features_ms) << " ms, tree "
              << static_cast<int>(report.tree_ms) << " ms\n";
    if (!tool.save_tree_file.empty()) trained.tree->Write(tool.save_tree_file);
    if (!tool.save_database_file.empty()) trained.database->Write(tool.save_database_file);
    database = trained.database;
  }
  std::string name = "vt:" + tool.windows + " " + tool.detectors + " k" + std::to_string(tool.neighbors);
  const std::optional<FeatureOptions>& trained_with = database->tree().feature_options();
  if (trained_with && trained_with->dog.first_octave_scale != 2)
    name += " octave-scale " + Shortest(trained_with->dog.first_octave_scale);
  name += tool.no_ratio_filter ? " no-delta" : " delta " + Shortest(tool.delta);
  name += tool.no_nms ? " no-NMS" : " NMS";
  if (tool.uint8) name += " uint8";
  return std::make_unique<VocabularyTreeFrameRecognizer>(database, options, name);
}

void DrawFrame(const AnnotatedSequence& sequence, const AnnotatedFrame& frame,
               const std::vector<Detection>& detections, const FrameScore& score, const std::string& folder) {
  cv::Mat image = cv::imread(sequence.Resolve(frame.image).string(), cv::IMREAD_COLOR);
  for (const GroundTruthObject& truth : frame.objects) {
    const cv::Scalar color = truth.ignore                ? cv::Scalar(160, 160, 160)
                             : truth.conditions.occluded ? cv::Scalar(0, 140, 255)
                                                         : cv::Scalar(0, 200, 0);
    cv::rectangle(image, cv::Rect(truth.box), color, 2);
  }
  for (size_t d = 0; d < detections.size(); ++d) {
    const cv::Scalar color = score.outcomes[d] == DetectionOutcome::kFalsePositive ? cv::Scalar(0, 0, 255)
                                                                                   : cv::Scalar(255, 80, 0);
    std::vector<cv::Point> outline;
    for (const cv::Point2d& p : detections[d].outline) outline.emplace_back(cvRound(p.x), cvRound(p.y));
    if (!outline.empty()) cv::polylines(image, outline, true, color, 1);
    cv::rectangle(image, cv::Rect(detections[d].box), color, 1);
    cv::putText(image, detections[d].object,
                cv::Point(cvRound(detections[d].box.x) + 3, cvRound(detections[d].box.y) + 14),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, color, 1);
  }
  const std::string name = std::filesystem::path(frame.image).filename().string();
  cv::imwrite((std::filesystem::path(folder) / name).string(), image);
}

using RecognizerFactory =
    std::function<std::unique_ptr<FrameRecognizer>(const AnnotatedSequence&, const ToolOptions&)>;

std::map<std::string, RecognizerFactory> MakeRecognizers() {
  return {{"sift", MakeSift}, {"vt", MakeVocabularyTree}};
}

// Options that only one method reads; naming one with the other method is a usage error.
const std::vector<std::string> kSiftOnly{
    "--preset",    "--exact",         "--ratio",         "--min-matches",   "--ransac",
    "--no-ransac", "--no-heuristics", "--no-homography", "--no-guided-matching", "--blurred-views",
    "--fixed-thresholds", "--every-match-counts", "--position-only"};
const std::vector<std::string> kVocabularyTreeOnly{"--windows",
                                                   "--no-ratio-filter",
                                                   "--uint8",
                                                   "--detectors",
                                                   "--branch-factor",
                                                   "--depth",
                                                   "--neighbors",
                                                   "--delta",
                                                   "--min-features",
                                                   "--window-sides",
                                                   "--window-step",
                                                   "--nms-overlap",
                                                   "--canny",
                                                   "--flood-blur",
                                                   "--background-sequence",
                                                   "--background-frames",
                                                   "--model-sides",
                                                   "--model-squeezes",
                                                   "--tree",
                                                   "--save-tree",
                                                   "--seed"};

// How often the proposals could have found each scored instance: a proposed window overlapping it
// by the scoring rule, whatever the classifier says (the recall ceiling of the windows).
struct ProposalSummary {
  size_t frames = 0, windows = 0, evaluated = 0, rejected_by_ratio = 0, background = 0, reported = 0;
  size_t instances = 0, covered = 0;
  void Add(const AnnotatedFrame& frame, const VocabularyTreeFrameRecognizer& recognizer) {
    ++frames;
    const DetectionStatistics& stats = recognizer.last_statistics();
    windows += stats.windows;
    evaluated += stats.windows_evaluated;
    rejected_by_ratio += stats.rejected_by_ratio;
    background += stats.background;
    reported += stats.reported;
    for (const GroundTruthObject& truth : frame.objects) {
      if (truth.ignore) continue;
      ++instances;
      const auto& proposed = recognizer.last_windows();
      covered += std::any_of(proposed.begin(), proposed.end(), [&](const cv::Rect& window) {
        return DetectionOverlap(truth, cv::Rect2d(window)) >= 0.5;
      });
    }
  }
  std::string Format() const {
    std::ostringstream out;
    const double n = std::max<size_t>(frames, 1);
    out << "\n#### Windows per frame (mean)\n\n| proposed | with enough features | rejected by delta | "
           "background | reported before NMS | instances with a proposed window of overlap >= 0.5 |\n"
           "|---:|---:|---:|---:|---:|---:|\n| "
        << std::fixed << std::setprecision(1) << windows / n << " | " << evaluated / n << " | "
        << rejected_by_ratio / n << " | " << background / n << " | " << reported / n << " | " << covered
        << " / " << instances << " |\n";
    return out.str();
  }
};

}  // namespace

int main(int argc, char** argv) {
  const std::map<std::string, RecognizerFactory> recognizers = MakeRecognizers();
  std::string sequence_file, method = "sift";
  ToolOptions tool;
  SequenceEvaluationOptions evaluation_options;
  int threads = 1;
  bool per_frame = false, default_malloc = false;
  std::string draw_dir;
  std::string preset_help = "SIFT preset:";
  for (const std::string& name : SiftRecognitionPresetNames())
    preset_help += "\n  " + DescribeSiftPreset(name);

  CLI::App app{"Evaluate an object recognizer on an annotated sequence (thesis ch. 5 tables)"};
  app.add_option("--sequence", sequence_file, "Annotated sequence (sequence.json)")
      ->required()
      ->check(CLI::ExistingFile);
  std::vector<std::string> method_names;
  for (const auto& [name, factory] : recognizers) method_names.push_back(name);
  app.add_option("--method", method, "Recognizer")->check(CLI::IsMember(method_names));
  app.add_option("--preset", tool.preset, preset_help)->check(CLI::IsMember(SiftRecognitionPresetNames()));
  app.add_option("--database", tool.database_file,
                 "Object database file (default: train from the sequence's models); with --method vt a "
                 "vocabulary database (train_vocabulary --database or --save-database), with --tree")
      ->check(CLI::ExistingFile);
  app.add_option("--save-database", tool.save_database_file, "Write the trained object database here");
  app.add_flag("--exact", tool.exact_matching, "Exact nearest neighbours instead of the kd-forest");
  app.add_option("--ratio", tool.distance_ratio, "Override: distance ratio (0 = per-detector default)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--min-matches", tool.min_matches, "Override: minimum matches per Hough bin and pose")
      ->check(CLI::Range(3, 1000));
  app.add_flag("--no-nms", tool.no_nms,
               "sift: Hough transform without non-maxima suppression (Table 5.1); vt: overlapping windows "
               "of one object are not reduced to the best one");
  app.add_flag("--ransac", tool.ransac, "Override: RANSAC before IRLS");
  app.add_flag("--no-ransac", tool.no_ransac, "Override: no RANSAC");
  app.add_flag("--no-heuristics", tool.no_heuristics, "Override: no heuristics");
  app.add_flag("--no-homography", tool.no_homography,
               "Override: report the affine outline (no homography refinement)");
  app.add_flag("--no-guided-matching", tool.no_guided,
               "Override: refine the homography on the ratio-test matches only (no guided matching)");
  app.add_flag("--every-match-counts", tool.every_match_counts,
               "Override: count every inlier toward min_matches, also several at one place "
               "(SiftRecognizerOptions::distinct_location_fraction = 0)");
  app.add_flag("--position-only", tool.position_only,
               "Override: inliers need not agree with the pose in orientation and scale "
               "(SiftRecognizerOptions::max_orientation_error_rad = 0)");
  app.add_option("--blurred-views", tool.blurred_views,
                 "Train extra model views motion-blurred by these lengths, model pixels (e.g. 18 27)")
      ->check(CLI::Range(1.01, 200.0));
  app.add_flag("--fixed-thresholds", tool.fixed_thresholds,
               "Override: the database's detector thresholds on every frame (by default they are scaled "
               "down on low-contrast frames)");
  std::string detections_out;
  app.add_option("--detections-out", detections_out,
                 "Write every frame's detections here as JSON (docs/sift_recognition.md)");
  // Vocabulary tree.
  app.add_option("--windows", tool.windows, "vt: window source (thesis 6.2)")
      ->check(CLI::IsMember({"floodcanny", "sliding"}));
  app.add_flag("--no-ratio-filter", tool.no_ratio_filter, "vt: no delta filter (eq. 6.7)");
  app.add_option("--delta", tool.delta, "vt: delta of eq. 6.7 (keep a window when V2 < delta V1)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_flag("--uint8", tool.uint8, "vt: uint8 document signatures (Table 6.1) instead of float32");
  app.add_option("--detectors", tool.detectors,
                 "vt: feature detectors, e.g. D, HE, M+HE (docs/features.md); with --tree, the ones it was "
                 "trained on (a tree that records them refuses others)");
  app.add_option("--first-octave-scale", tool.first_octave_scale,
                 "vt: DoG first octave of the training, 2 (doubled) to 1 (the image's resolution); with "
                 "--tree, frames follow the tree's recorded options (the library defaults if it records none)")
      ->check(CLI::Range(1.0, 2.0));
  app.add_option("--branch-factor", tool.branch_factor, "vt: tree branch factor k")
      ->check(CLI::Range(2, 4096));
  app.add_option("--depth", tool.depth, "vt: tree depth L")->check(CLI::Range(1, 12));
  app.add_option("--neighbors", tool.neighbors, "vt: k of the k-NN vote")->check(CLI::Range(1, 1000));
  app.add_option("--min-features", tool.min_features, "vt: windows with fewer features are skipped")
      ->check(CLI::Range(1, 100000));
  app.add_option("--window-sides", tool.window_sides,
                 "vt: sliding-window sides MIN MAX, px (default 140 220)")
      ->expected(2)
      ->check(CLI::Range(1, 10000));
  app.add_option("--window-step", tool.window_step, "vt: sliding-window grid step, px")
      ->check(CLI::Range(1, 1000));
  app.add_option("--canny", tool.canny, "vt: floodcanny Canny thresholds LOW HIGH (default 40 120)")
      ->expected(2)
      ->check(CLI::Range(0.0, 10000.0));
  app.add_option("--flood-blur", tool.flood_blur,
                 "vt: floodcanny Gaussian sigma before Canny, px (default 1)")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--nms-overlap", tool.nms_overlap,
                 "vt: NMS drops a weaker detection of the same object overlapping a stronger one by more "
                 "than this IoU")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--background-sequence", tool.background_sequence,
                 "vt: a separate training sequence (e.g. make_sequence --seed 2) whose windows away from "
                 "its objects become background documents; never the evaluated one")
      ->check(CLI::ExistingFile);
  app.add_option("--background-frames", tool.background_frames,
                 "vt: use at most this many frames of the background sequence, evenly spread (0 = all)");
  app.add_option("--model-sides", tool.model_sides,
                 "vt: longer sides of the scaled model documents, px (default 480 320 220 150)")
      ->check(CLI::Range(16, 10000));
  app.add_option("--model-squeezes", tool.model_squeezes,
                 "vt: horizontal squeezes of the model documents, (0, 1] (default 1 0.75 0.5)")
      ->check(CLI::Range(0.01, 1.0));
  app.add_option("--tree", tool.tree_file, "vt: vocabulary tree file (with --database) instead of training")
      ->check(CLI::ExistingFile);
  app.add_option("--save-tree", tool.save_tree_file, "vt: write the trained tree here");
  app.add_option("--seed", tool.seed, "vt: seed of the tree training and background windows");
  app.add_option("--max-frames", evaluation_options.max_frames, "Evaluate only the first N frames (0 = all)");
  app.add_option("--threads", threads, "OpenCV threads (1 = the one-core setting of the benchmarks)")
      ->check(CLI::Range(0, 256));
  app.add_flag("--per-frame", per_frame, "Print each frame's detections and outcome");
  app.add_option(
         "--draw", draw_dir,
         "Write each frame here with ground truth (green; orange occluded; grey ignored) and detections "
         "(blue true positive, red false positive)")
      ->check(CLI::ExistingDirectory);
  app.add_flag("--default-malloc", default_malloc,
               "Keep glibc's malloc defaults (by default large blocks are kept: DoG pyramids are otherwise "
               "mmapped and faulted in again every frame, up to 5x the DoG time; docs/sift_recognition.md)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error) == 0 ? 0 : 2;
  }
  const auto usage_error = [](const std::string& message) {
    std::cerr << "evaluate_recognition: " << message << "\nRun with --help for more information.\n";
    return 2;
  };
  for (const std::string& flag : method == "vt" ? kSiftOnly : kVocabularyTreeOnly) {
    if (app.count(flag) > 0)
      return usage_error(flag + " applies to --method " + (method == "vt" ? "sift" : "vt") + " only");
  }
  if (method == "vt") {
    if (!tool.database_file.empty() && tool.tree_file.empty())
      return usage_error("--database with --method vt needs --tree (the tree the database was built on)");
    if (!tool.tree_file.empty() && tool.database_file.empty()) return usage_error("--tree needs --database");
    if (!tool.database_file.empty() &&
        (!tool.background_sequence.empty() || !tool.model_sides.empty() || !tool.model_squeezes.empty() ||
         app.count("--branch-factor") > 0 || app.count("--depth") > 0)) {
      return usage_error(
          "--database/--tree load a trained recognizer: training options (--background-sequence, "
          "--model-sides, --model-squeezes, --branch-factor, --depth) do not apply");
    }
    if (!tool.canny.empty() && tool.canny[0] > tool.canny[1])
      return usage_error("--canny: LOW must not exceed HIGH");
    if (!tool.window_sides.empty() && tool.window_sides[0] > tool.window_sides[1])
      return usage_error("--window-sides: MIN must not exceed MAX");
    if (!tool.background_sequence.empty() && std::filesystem::weakly_canonical(tool.background_sequence) ==
                                                 std::filesystem::weakly_canonical(sequence_file)) {
      return usage_error(
          "--background-sequence is the evaluated sequence: background documents must not come from the "
          "scored frames");
    }
  }
  if (!default_malloc) robotd::KeepImageBuffersInHeap();

  return robotd::RunTool("evaluate_recognition", [&] {
    cv::setNumThreads(threads);
    const AnnotatedSequence sequence = ReadAnnotatedSequence(sequence_file);
    std::unique_ptr<FrameRecognizer> recognizer = recognizers.at(method)(sequence, tool);
    const auto* vocabulary = dynamic_cast<const VocabularyTreeFrameRecognizer*>(recognizer.get());
    ProposalSummary proposals;
    std::vector<FrameDetections> exported;
    const RecognitionEvaluation evaluation = EvaluateSequence(
        sequence, *recognizer, evaluation_options,
        [&](const AnnotatedFrame& frame, const std::vector<Detection>& detections, const FrameScore& score) {
          if (!detections_out.empty())
            exported.push_back({exported.size(), frame.image, frame.sequence, detections});
          if (vocabulary != nullptr) proposals.Add(frame, *vocabulary);
          if (!draw_dir.empty()) DrawFrame(sequence, frame, detections, score, draw_dir);
          if (!per_frame) return;
          std::cout << frame.image << ":";
          for (size_t d = 0; d < detections.size(); ++d) {
            const char* outcome = score.outcomes[d] == DetectionOutcome::kTruePositive    ? "TP"
                                  : score.outcomes[d] == DetectionOutcome::kFalsePositive ? "FP"
                                                                                          : "ignored";
            std::cout << " " << detections[d].object << "(" << outcome << ", " << detections[d].inliers
                      << ")";
          }
          for (size_t t = 0; t < frame.objects.size(); ++t)
            if (!score.truth_found[t] && !frame.objects[t].ignore)
              std::cout << " missed:" << frame.objects[t].object;
          std::cout << "\n";
        });
    if (!detections_out.empty()) {
      robotd::WriteFileAtomically(detections_out,
                                  FormatDetectionsFile(recognizer->Name(), sequence_file, exported));
      std::cerr << "evaluate_recognition: wrote " << exported.size() << " frames' detections to "
                << detections_out << "\n";
    }
    std::cout << evaluation.FormatTables();
    if (vocabulary != nullptr) std::cout << proposals.Format();
  });
}
