#pragma once
// What a recognizer reports for one object found in one frame. The SIFT recognizer (ch. 5) and
// the vocabulary-tree recognizer (ch. 6) both produce it, so one harness scores both.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "core/enum_names.h"

namespace robotd::perception {

enum class RecognitionMethod { kSift, kVocabularyTree };
// The names detection files and logs use.
inline constexpr EnumName<RecognitionMethod> kRecognitionMethodNames[] = {
    {RecognitionMethod::kSift, "sift"}, {RecognitionMethod::kVocabularyTree, "vocabulary_tree"}};

// Which model -> frame mapping produced the outline: none (a window, e.g. the vocabulary tree),
// the affine pose of thesis ch. 5, or the homography refined on it (issue 18).
enum class PoseModel { kNone, kAffine, kHomography };
inline constexpr EnumName<PoseModel> kPoseModelNames[] = {
    {PoseModel::kNone, "none"}, {PoseModel::kAffine, "affine"}, {PoseModel::kHomography, "homography"}};
inline std::string_view PoseModelName(PoseModel model) { return NameIn(kPoseModelNames, model, "none"); }

struct Detection {
  std::string object;                       // name of the object in the database
  cv::Rect2d box;                           // axis-aligned bounding box in frame pixels
  std::vector<cv::Point2d> outline;         // projected model outline (4 corners) when a pose is known
  cv::Matx23d affine = cv::Matx23d::eye();  // model -> frame, when the method estimates one
  bool has_affine = false;
  // model -> frame (frame ~ homography * [x; y; 1]); meaningful when pose_model is kHomography,
  // otherwise the affine as a homography (or identity without a pose).
  cv::Matx33d homography = cv::Matx33d::eye();
  PoseModel pose_model = PoseModel::kNone;  // the model `outline` was projected with
  int inliers = 0;                          // supporting matches (SIFT) or features in the window (VT)
  double score = 0;                         // method-specific confidence, higher is better
  RecognitionMethod method = RecognitionMethod::kSift;
  uint64_t frame_sequence = 0;
};

}  // namespace robotd::perception
