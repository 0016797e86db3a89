#include "daemon/recognition_models.h"

#include <algorithm>

#include "core/options_check.h"
#include "perception/features/feature_options_file.h"

namespace robotd {

void RecognitionOptions::Check() const {
  const auto& names = PolicyNames();
  OptionsCheck("RecognitionOptions")
      .That(std::find(names.begin(), names.end(), policy) != names.end(), "policy",
            "must be sift, vt or both, got \"" + policy + "\"")
      .NotEmpty("objects", objects.string())
      .NotEmpty("vocabulary_tree", vocabulary_tree.string())
      .NotEmpty("vocabulary_database", vocabulary_database.string());
}

const std::vector<std::string>& PolicyNames() {
  static const std::vector<std::string> names = {"sift", "vt", "both"};
  return names;
}

bool PolicyUses(const std::string& policy, const std::string& method) {
  return policy == method || (policy == "both" && (method == "sift" || method == "vt"));
}

std::filesystem::path ModelPath(const std::filesystem::path& data_dir, const std::filesystem::path& file) {
  return file.is_absolute() ? file : data_dir / file;
}

bool RecognitionModels::Supports(const std::string& policy) const {
  if (PolicyUses(policy, "sift") && sift == nullptr) return false;
  if (PolicyUses(policy, "vt") && vocabulary == nullptr) return false;
  return PolicyUses(policy, "sift") || PolicyUses(policy, "vt");
}

bool RecognitionModels::SharesFeatures() const {
  if (objects == nullptr || vocabulary == nullptr) return false;
  const perception::VocabularyTree& tree = vocabulary->tree();
  return objects->detectors() == tree.detectors() && tree.feature_options().has_value() &&
         perception::FeatureOptionsDifference(objects->feature_options(), *tree.feature_options()).empty();
}

nlohmann::json RecognitionModels::List() const {
  nlohmann::json list = nlohmann::json::object();
  if (objects) {
    nlohmann::json entries = nlohmann::json::array();
    for (const perception::ObjectModel& model : objects->objects()) {
      size_t features = 0;
      for (const perception::ObjectView& view : model.views) features += view.features.size();
      entries.push_back({{"name", model.name}, {"views", model.views.size()}, {"features", features}});
    }
    list["sift"] = {{"detectors", objects->detectors()},
                    {"first_octave_scale", objects->feature_options().dog.first_octave_scale},
                    {"objects", entries}};
  }
  if (vocabulary) {
    nlohmann::json classes = nlohmann::json::array();
    for (const std::string& name : vocabulary->classes()) classes.push_back(name);
    const perception::VocabularyTree& tree = vocabulary->tree();
    list["vt"] = {{"detectors", tree.detectors()},
                  {"first_octave_scale", tree.feature_options()
                                             ? nlohmann::json(tree.feature_options()->dog.first_octave_scale)
                                             : nlohmann::json()},
                  {"tree", {{"branch_factor", tree.shape().branch_factor}, {"depth", tree.shape().depth}}},
                  {"documents", vocabulary->document_count()},
                  {"classes", classes}};
  }
  return list;
}

RecognitionModels LoadRecognitionModels(const RecognitionOptions& options,
                                        const std::filesystem::path& data_dir) {
  RecognitionModels models;
  if (PolicyUses(options.policy, "sift")) {
    const std::filesystem::path path = ModelPath(data_dir, options.objects);
    try {
      auto objects =
          std::make_shared<const perception::SiftObjectDatabase>(perception::SiftObjectDatabase::Load(path));
      perception::SiftRecognizerOptions sift;
      sift.detectors = objects->detectors();
      models.sift = std::make_shared<const perception::SiftRecognizer>(objects, sift);
      models.objects = std::move(objects);
    } catch (const std::exception& error) {
      // FileError names the file; a valid but unusable database (no object) names it here.
      const std::string what = error.what();
      models.errors.push_back(what.find(path.string()) == std::string::npos ? path.string() + ": " + what
                                                                            : what);
    }
  }
  if (PolicyUses(options.policy, "vt")) {
    const std::filesystem::path tree_path = ModelPath(data_dir, options.vocabulary_tree);
    const std::filesystem::path database_path = ModelPath(data_dir, options.vocabulary_database);
    try {
      auto tree =
          std::make_shared<const perception::VocabularyTree>(perception::VocabularyTree::Read(tree_path));
      if (tree->detectors().empty()) {
        throw std::runtime_error(
            tree_path.string() +
            ": the tree does not record the detectors it was trained on (format 1, or trained "
            "from descriptor files); retrain it with train_vocabulary on images");
      }
      models.vocabulary = std::make_shared<const perception::VocabularyDatabase>(
          perception::VocabularyDatabase::Read(database_path, tree));
    } catch (const std::exception& error) {
      models.errors.push_back(error.what());
    }
  }
  return models;
}

}  // namespace robotd
