#include "daemon/recognition_worker.h"

#include <chrono>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "perception/sift_recognition/sift_frame_recognizer.h"

namespace robotd {

namespace recognition_worker {

void ScaleDetection(perception::Detection& detection, double factor) {
  detection.box = cv::Rect2d(detection.box.x * factor, detection.box.y * factor, detection.box.width * factor,
                             detection.box.height * factor);
  for (cv::Point2d& corner : detection.outline) corner *= factor;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) detection.affine(r, c) *= factor;
  const cv::Matx33d scale(factor, 0, 0, 0, factor, 0, 0, 0, 1);
  detection.homography = scale * detection.homography;
}

void AppendStages(const char* method, const std::vector<perception::StageTime>& stages,
                  std::vector<perception::StageTime>& out) {
  for (const perception::StageTime& stage : stages)
    out.push_back({std::string(method) + "." + stage.stage, stage.milliseconds});
}

}  // namespace recognition_worker

FrameWorkResult RecognitionWorker::Process(const drivers::Frame& frame, const WorkPlan& plan) {
  const std::shared_ptr<const RecognitionModels> models = models_();
  if (models == nullptr || !models->Supports(plan.method))
    throw std::runtime_error("the models for \"" + plan.method + "\" are not loaded");
  FrameWorkResult result;
  cv::Mat image = frame.image;
  if (plan.scale < 1) {
    const auto start = std::chrono::steady_clock::now();
    cv::resize(frame.image, image, cv::Size(), plan.scale, plan.scale, cv::INTER_AREA);
    result.stages.push_back(
        {"resize",
         std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count()});
  }
  if (vt_models_ != models) {
    vt_.reset();
    shares_features_ = models->SharesFeatures();
    vt_models_ = models;
  }
  // With "both", the vocabulary tree reuses SIFT's features when the two sets of models were
  // extracted alike. On a low-contrast frame those are found at SIFT's adapted thresholds
  // (FrameAdaptationOptions), which the tree then sees too: the same contrast normalization.
  const bool share = shares_features_ && PolicyUses(plan.method, "sift") && PolicyUses(plan.method, "vt");
  perception::FeatureSet sift_features;
  if (PolicyUses(plan.method, "sift")) {
    perception::SiftRecognitionStatistics statistics;
    std::vector<perception::Detection> found =
        models->sift->Recognize(image, frame.sequence, &statistics, share ? &sift_features : nullptr);
    recognition_worker::AppendStages("sift", perception::SiftStageTimes(statistics), result.stages);
    result.detections.insert(result.detections.end(), found.begin(), found.end());
  }
  if (PolicyUses(plan.method, "vt")) {
    if (vt_ == nullptr) {
      perception::VocabularyTreeRecognizerOptions options;
      options.detectors = models->vocabulary->tree().detectors();
      vt_ = std::make_unique<perception::VocabularyTreeFrameRecognizer>(models->vocabulary, options, "vt");
    }
    std::vector<perception::StageTime> stages;
    std::vector<perception::Detection> found =
        share ? vt_->RecognizeFeatures(image, sift_features, frame.sequence, stages)
              : vt_->Recognize(image, frame.sequence, stages);
    recognition_worker::AppendStages("vt", stages, result.stages);
    result.detections.insert(result.detections.end(), found.begin(), found.end());
  }
  if (plan.scale < 1) {
    for (perception::Detection& detection : result.detections)
      recognition_worker::ScaleDetection(detection, 1 / plan.scale);
  }
  return result;
}

}  // namespace robotd
