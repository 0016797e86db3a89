// evaluate_recognition: runs an object recognizer over an annotated sequence (e.g. one written by
// make_sequence) and prints the thesis' tables (recall / precision / F per object, category,
// image condition and overall; time per frame by stage).
//   evaluate_recognition --sequence out/seq1/sequence.json --preset config4
// Recognizers are registered by name in MakeRecognizers(); the vocabulary-tree recognizer plugs
// in there by implementing perception::FrameRecognizer. Exit: 0 done, 1 failure, 2 usage.
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "perception/evaluation/recognition_evaluation.h"
#include "perception/sift_recognition/sift_frame_recognizer.h"
#include "perception/sift_recognition/sift_presets.h"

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
};

SiftObjectDatabase TrainFromSequence(const AnnotatedSequence& sequence, const std::string& detectors) {
  SiftObjectDatabase database(detectors);
  for (const SequenceObject& object : sequence.objects) {
    std::vector<ModelImage> images;
    for (const std::string& file : object.model_images) {
      const cv::Mat image = cv::imread(sequence.Resolve(file).string(), cv::IMREAD_COLOR);
      if (image.empty())
        throw std::runtime_error(sequence.Resolve(file).string() + ": cannot read the model image");
      images.push_back({image, {}, {}});
    }
    if (images.empty()) {
      std::cerr << "evaluate_recognition: object \"" << object.name << "\" has no model image; skipped\n";
      continue;
    }
    try {
      database.AddObject(object.name, images);
    } catch (const std::invalid_argument& error) {  // e.g. an untextured model without features
      std::cerr << "evaluate_recognition: object \"" << object.name << "\" not trained: " << error.what()
                << "\n";
    }
  }
  return database;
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
  auto database = std::make_shared<SiftObjectDatabase>(tool.database_file.empty()
                                                           ? TrainFromSequence(sequence, options.detectors)
                                                           : SiftObjectDatabase::Load(tool.database_file));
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
  return std::make_unique<SiftFrameRecognizer>(SiftRecognizer(database, options), name);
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

std::map<std::string, RecognizerFactory> MakeRecognizers() { return {{"sift", MakeSift}}; }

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
                 "Object database file (default: train from the sequence's models)")
      ->check(CLI::ExistingFile);
  app.add_option("--save-database", tool.save_database_file, "Write the trained object database here");
  app.add_flag("--exact", tool.exact_matching, "Exact nearest neighbours instead of the kd-forest");
  app.add_option("--ratio", tool.distance_ratio, "Override: distance ratio (0 = per-detector default)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--min-matches", tool.min_matches, "Override: minimum matches per Hough bin and pose")
      ->check(CLI::Range(3, 1000));
  app.add_flag("--no-nms", tool.no_nms,
               "Override: Hough transform without non-maxima suppression (Table 5.1)");
  app.add_flag("--ransac", tool.ransac, "Override: RANSAC before IRLS");
  app.add_flag("--no-ransac", tool.no_ransac, "Override: no RANSAC");
  app.add_flag("--no-heuristics", tool.no_heuristics, "Override: no heuristics");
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
  CLI11_PARSE(app, argc, argv);
  if (!default_malloc) {
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
  }

  try {
    cv::setNumThreads(threads);
    const AnnotatedSequence sequence = ReadAnnotatedSequence(sequence_file);
    std::unique_ptr<FrameRecognizer> recognizer = recognizers.at(method)(sequence, tool);
    const RecognitionEvaluation evaluation = EvaluateSequence(
        sequence, *recognizer, evaluation_options,
        [&](const AnnotatedFrame& frame, const std::vector<Detection>& detections, const FrameScore& score) {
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
    std::cout << evaluation.FormatTables();
  } catch (const std::exception& error) {
    std::cerr << "evaluate_recognition: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
