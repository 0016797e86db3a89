#pragma once
// The object models recognition runs on, as named by the [recognition] section: the SIFT object
// database (a `robotd-objects` file) and the vocabulary tree with its database. Loading never
// throws: what could not be loaded is reported per file (`status`, the log) and the methods that
// need it stay off. The models are immutable once loaded; a reload builds a new set, and frames in
// flight finish on the set they started with.
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "perception/sift_recognition/object_database.h"
#include "perception/sift_recognition/sift_recognizer.h"
#include "perception/vocabulary_tree/vocabulary_database.h"

namespace robotd {

struct RecognitionOptions {
  bool enabled = true;  // false: no models are loaded and every frame is skipped ("disabled")
  // What runs on every frame: "sift", "vt" or "both" (a fixed policy until the method selector).
  std::string policy = "sift";
  // Model files, relative to the data directory unless absolute (configuration.md).
  std::filesystem::path objects = "objects.rdb";
  std::filesystem::path vocabulary_tree = "objects.vt";
  std::filesystem::path vocabulary_database = "objects.vtdb";
  // On the simulated robot, build missing model files from the world's posters (in the
  // background; recognition starts once they are written).
  bool build_from_world = true;

  void Check() const;  // throws std::invalid_argument naming the field
};

// The methods a policy runs: "sift" -> {sift}, "vt" -> {vt}, "both" -> {sift, vt}.
bool PolicyUses(const std::string& policy, const std::string& method);
const std::vector<std::string>& PolicyNames();

struct RecognitionModels {
  std::shared_ptr<const perception::SiftObjectDatabase> objects;     // null unless loaded
  std::shared_ptr<const perception::SiftRecognizer> sift;            // over `objects`
  std::shared_ptr<const perception::VocabularyDatabase> vocabulary;  // built; null unless loaded
  std::vector<std::string> errors;  // one line per file that could not be loaded

  // Whether every model `policy` needs is here.
  bool Supports(const std::string& policy) const;
  // Whether the object database and the vocabulary tree were extracted alike (same detectors and
  // feature options), so that one extraction per frame serves both.
  bool SharesFeatures() const;
  // objects.list: per method, the objects and what they were built with.
  nlohmann::json List() const;
};

// Loads what `options.policy` needs from `data_dir` (a file the policy does not use is not read).
RecognitionModels LoadRecognitionModels(const RecognitionOptions& options,
                                        const std::filesystem::path& data_dir);

std::filesystem::path ModelPath(const std::filesystem::path& data_dir, const std::filesystem::path& file);

}  // namespace robotd
