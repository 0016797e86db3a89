#pragma once
// The object models of the SIFT recognizer (thesis ch. 5): per object one or more model images
// ("views"), each kept as its local features and the model outline in model pixels. The thesis
// trains from one good-quality 640x480 photo per object (5.2, "Training Image Size"). Persisted in
// a versioned container (core/binary_format.h); a corrupt file is rejected by name.
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "perception/features/feature.h"
#include "perception/features/feature_options.h"

namespace robotd::perception {

// One model image reduced to what recognition needs.
struct ObjectView {
  cv::Size image_size;  // model image, pixels
  std::vector<cv::Point2f>
      outline;          // object outline in model pixels (the box corners, clockwise from top-left)
  FeatureSet features;  // features inside the outline
};

struct ObjectModel {
  std::string name;
  std::vector<ObjectView> views;
};

// A model image with an optional region of interest: only features inside the mask (non-zero)
// and inside the box are kept; the outline is the box, else the mask's bounding box, else the image.
struct ModelImage {
  cv::Mat image;                // 8-bit grey or BGR
  cv::Mat mask;                 // optional, CV_8U, same size as image
  std::optional<cv::Rect> box;  // optional, pixels
};

class SiftObjectDatabase {
 public:
  // `detectors` is a detector combination ("D", "HEL", "M+HA+HE"; features/detect_features.h).
  // Frames must be described the same way, so the recognizer takes it from here.
  // Throws std::invalid_argument for an unknown detector label or an out-of-range option.
  explicit SiftObjectDatabase(std::string detectors = "D", FeatureOptions feature_options = {});

  // Extracts features from every image and adds the object. Throws std::invalid_argument when the
  // name is empty or already used, an image/mask/box is invalid, or no view has any feature.
  const ObjectModel& AddObject(const std::string& name, const std::vector<ModelImage>& images);
  // Adds an object whose views were prepared elsewhere (features already extracted).
  const ObjectModel& AddObject(ObjectModel model);
  // Returns false when there is no such object.
  bool RemoveObject(const std::string& name);

  std::vector<std::string> ObjectNames() const;
  const ObjectModel* FindObject(const std::string& name) const;
  const std::vector<ObjectModel>& objects() const { return objects_; }
  size_t FeatureCount() const;
  const std::string& detectors() const { return detectors_; }
  const FeatureOptions& feature_options() const { return feature_options_; }
  // Changes each time an object is added or removed (indexes built over the database check it).
  uint64_t revision() const { return revision_; }

  // Atomic write (temp file, fsync, rename); throws robotd::FileError. The file keeps the detector
  // combination and the feature options, so a loaded database describes frames as it was built.
  void Save(const std::filesystem::path& path) const;
  // Throws robotd::FileError naming the file for a missing, corrupt, truncated or foreign file.
  // Reads format versions 1 (no stored options: the defaults), 2 (no first_octave_scale: 2, the
  // doubled octave they were built with) and 3.
  static SiftObjectDatabase Load(const std::filesystem::path& path);

 private:
  std::string detectors_;
  FeatureOptions feature_options_;
  std::vector<ObjectModel> objects_;
  uint64_t revision_ = 0;
};

// The features of `image` inside `mask`/`box` and the outline they belong to (used by AddObject;
// public so that tools can show what a model keeps).
ObjectView MakeObjectView(const ModelImage& model_image, const std::string& detectors,
                          const FeatureOptions& feature_options);

}  // namespace robotd::perception
