#pragma once
// An annotated test sequence (thesis 5.1, IIIA30): frames on disk with, per frame, the
// ground-truth box of every object instance and its image conditions (blurred, occluded,
// illumination). Stored as JSON beside the frames so that real sequences can be annotated by hand
// or converted from other tools; image paths are relative to the JSON file's folder.
#include <filesystem>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace robotd::perception {

class SequenceFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Image conditions of Table 5.5.
struct ImageConditions {
  bool blurred = false;       // motion blur
  bool occluded = false;      // part of the object is hidden; only the visible part is annotated (eq. 5.4)
  bool illumination = false;  // in a highlight or shadow, low contrast
  bool operator==(const ImageConditions&) const = default;
};

struct GroundTruthObject {
  std::string object;  // name as in the object database
  cv::Rect2d box;      // visible part, frame pixels
  ImageConditions conditions;
  // Too small or too hidden to be expected: neither a miss when not found nor a false positive
  // when found (PASCAL VOC's "difficult").
  bool ignore = false;
};

struct AnnotatedFrame {
  std::string image;           // path relative to the sequence file
  uint64_t sequence = 0;       // frame number
  ImageConditions conditions;  // of the whole frame (blur, illumination); used for false positives
  std::vector<GroundTruthObject> objects;
};

// An object class of the sequence and the model image(s) to train it from.
struct SequenceObject {
  std::string name;
  std::vector<std::string> model_images;  // relative to the sequence file
  std::string category = "textured";      // thesis Table 5.6 groups: "textured", "repetitive", "untextured"
};

struct AnnotatedSequence {
  std::string name;
  std::vector<SequenceObject> objects;
  std::vector<AnnotatedFrame> frames;
  std::filesystem::path base_dir;  // folder of the sequence file (set by Read)

  const SequenceObject* FindObject(const std::string& name) const;
  std::filesystem::path Resolve(const std::string& relative) const { return base_dir / relative; }
};

// Throws SequenceFormatError naming the file and the offending field; FileError when unreadable.
AnnotatedSequence ReadAnnotatedSequence(const std::filesystem::path& file);
// Atomic write of the JSON (frames are written separately by whoever makes them).
void WriteAnnotatedSequence(const std::filesystem::path& file, const AnnotatedSequence& sequence);

}  // namespace robotd::perception
