// robotd-objects: the object database of the SIFT recognizer (perception/sift_recognition).
//
//   robotd-objects add objects.rdb book photos/book_front.png photos/book_back.png [--box 10,20,300,400]
//   robotd-objects add objects.rdb mug mug.png --mask mug_mask.png --detectors D --max-features 1500
//   robotd-objects list objects.rdb [--json]
//   robotd-objects remove objects.rdb book
//
// `add` creates the file when it does not exist (with --detectors and --max-features; later adds
// use what the file says). Every change is written atomically: a failed add leaves the file as it
// was. Exit: 0 done, 1 failure (unreadable image, corrupt file, unknown object), 2 usage.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/tool_main.h"
#include "perception/sift_recognition/object_database.h"

namespace fs = std::filesystem;
using robotd::perception::ModelImage;
using robotd::perception::ObjectModel;
using robotd::perception::SiftObjectDatabase;

namespace {

// A user error the tool reports and exits 1 for.
struct ToolError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

cv::Rect ParseBox(const std::string& text) {
  std::istringstream in(text);
  int values[4];
  char comma = 0;
  for (int i = 0; i < 4; ++i) {
    if (!(in >> values[i]))
      throw CLI::ValidationError("--box", "expected X,Y,W,H in pixels, got '" + text + "'");
    if (i < 3 && (!(in >> comma) || comma != ','))
      throw CLI::ValidationError("--box", "expected X,Y,W,H in pixels, got '" + text + "'");
  }
  if (in >> comma) throw CLI::ValidationError("--box", "trailing text in '" + text + "'");
  if (values[2] <= 0 || values[3] <= 0)
    throw CLI::ValidationError("--box", "width and height must be positive in '" + text + "'");
  return {values[0], values[1], values[2], values[3]};
}

cv::Mat ReadImage(const std::string& file, int flags) {
  cv::Mat image = cv::imread(file, flags);
  if (image.empty())
    throw ToolError(file + ": cannot read the image (missing or not an image format OpenCV reads)");
  return image;
}

struct AddOptions {
  std::string database;
  std::string name;
  std::vector<std::string> images;
  std::string box;
  std::string mask;
  std::string detectors = "D";
  int max_features = 0;
};

int Add(const AddOptions& options, const CLI::App& command) {
  std::optional<SiftObjectDatabase> database;
  if (fs::exists(options.database)) {
    database.emplace(SiftObjectDatabase::Load(options.database));
    if (command.count("--detectors") > 0 || command.count("--max-features") > 0)
      std::cerr << "robotd-objects: " << options.database << " exists; its detectors ("
                << database->detectors() << ") and feature options are kept\n";
  } else {
    robotd::perception::FeatureOptions features;
    features.max_features_per_detector = options.max_features;
    try {
      database.emplace(options.detectors, features);
    } catch (const std::invalid_argument& error) {
      throw ToolError(std::string("--detectors/--max-features: ") + error.what());
    }
  }
  std::optional<cv::Rect> box;
  if (!options.box.empty()) box = ParseBox(options.box);
  cv::Mat mask;
  if (!options.mask.empty()) mask = ReadImage(options.mask, cv::IMREAD_GRAYSCALE);
  std::vector<ModelImage> images;
  for (const std::string& file : options.images)
    images.push_back({ReadImage(file, cv::IMREAD_COLOR), mask, box});
  try {
    const ObjectModel& model = database->AddObject(options.name, images);
    size_t features = 0;
    for (const auto& view : model.views) features += view.features.size();
    database->Save(options.database);
    std::cout << "added \"" << model.name << "\": " << model.views.size() << " view(s), " << features
              << " features; " << options.database << " now holds " << database->objects().size()
              << " object(s)\n";
  } catch (const std::invalid_argument& error) {
    throw ToolError(error.what());
  }
  return 0;
}

int List(const std::string& file, bool json) {
  const SiftObjectDatabase database = SiftObjectDatabase::Load(file);
  nlohmann::json objects = nlohmann::json::array();
  for (const ObjectModel& model : database.objects()) {
    size_t features = 0;
    nlohmann::json views = nlohmann::json::array();
    for (const auto& view : model.views) {
      features += view.features.size();
      views.push_back({{"width", view.image_size.width},
                       {"height", view.image_size.height},
                       {"features", view.features.size()}});
    }
    objects.push_back({{"name", model.name}, {"views", views}, {"features", features}});
  }
  if (json) {
    std::cout << nlohmann::json{{"file", file},
                                {"detectors", database.detectors()},
                                {"max_features_per_detector",
                                 database.feature_options().max_features_per_detector},
                                {"features", database.FeatureCount()},
                                {"objects", objects}}
                     .dump(2)
              << "\n";
    return 0;
  }
  std::cout << file << ": " << database.objects().size() << " object(s), " << database.FeatureCount()
            << " features, detectors " << database.detectors();
  if (database.feature_options().max_features_per_detector > 0)
    std::cout << ", at most " << database.feature_options().max_features_per_detector << " per detector";
  std::cout << "\n";
  for (const auto& object : objects)
    std::cout << "  " << object["name"].get<std::string>() << ": " << object["views"].size() << " view(s), "
              << object["features"].get<size_t>() << " features\n";
  return 0;
}

int Remove(const std::string& file, const std::string& name) {
  SiftObjectDatabase database = SiftObjectDatabase::Load(file);
  if (!database.RemoveObject(name)) {
    std::string known;
    for (const std::string& n : database.ObjectNames()) known += (known.empty() ? "" : ", ") + n;
    throw ToolError(file + ": no object \"" + name + "\" (objects: " + (known.empty() ? "none" : known) +
                    ")");
  }
  database.Save(file);
  std::cout << "removed \"" << name << "\"; " << file << " now holds " << database.objects().size()
            << " object(s)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"robotd-objects: builds and edits the object database of the SIFT recognizer"};
  app.require_subcommand(1);

  AddOptions add;
  CLI::App* add_command = app.add_subcommand("add", "add an object from one or more model images");
  add_command->add_option("database", add.database, "database file (created when missing)")->required();
  add_command->add_option("name", add.name, "object name (unique)")->required();
  add_command->add_option("images", add.images, "model images, one view each")->required();
  add_command->add_option("--box", add.box, "keep only features inside X,Y,W,H (pixels), every image");
  add_command->add_option("--mask", add.mask, "keep only features where this grey image is non-zero")
      ->check(CLI::ExistingFile);
  add_command
      ->add_option("--detectors", add.detectors, "detector combination of a new file (D, HEL, M+HA+HE)")
      ->capture_default_str();
  add_command->add_option("--max-features", add.max_features, "cap per detector of a new file (0 = none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();

  std::string file, name;
  bool json = false;
  CLI::App* list_command = app.add_subcommand("list", "list the objects and their features");
  list_command->add_option("database", file, "database file")->required();
  list_command->add_flag("--json", json, "machine-readable output");
  CLI::App* remove_command = app.add_subcommand("remove", "remove an object");
  remove_command->add_option("database", file, "database file")->required();
  remove_command->add_option("name", name, "object name")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error) == 0 ? 0 : 2;
  }
  return robotd::RunTool("robotd-objects", [&]() -> int {
    try {
      if (add_command->parsed()) return Add(add, *add_command);
      if (list_command->parsed()) return List(file, json);
      return Remove(file, name);
    } catch (const CLI::ValidationError& error) {  // a usage error found while running: status 2
      std::cerr << "robotd-objects: " << error.what() << "\n";
      return 2;
    }
  });
}
