// train_vocabulary: trains a vocabulary tree by hierarchical k-means (thesis ch. 6) from images
// (features detected with the perception/features detectors) or from descriptor files, and
// writes it in the robotd tree format. Optionally also writes a database with one document per
// input, labelled by the input's folder name (images) or file name (descriptor files).
//
//   train_vocabulary -o tree.vt --branch 9 --depth 4 images/ more.png descriptors.yml
//
// Descriptor files: OpenCV FileStorage (.yml .yaml .xml .json, optionally .gz) holding an
// N x 128 CV_8U or CV_32F matrix named "descriptors", or raw .u8 files of N x 128 bytes.
// Float descriptors with values <= 1 are taken as unit-norm SIFT and stored as 512 x value.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "perception/features/detect_features.h"
#include "perception/vocabulary_tree/descriptor_encoding.h"
#include "perception/vocabulary_tree/vocabulary_database.h"
#include "perception/vocabulary_tree/vocabulary_tree_training.h"

namespace fs = std::filesystem;
using namespace robotd::perception;

namespace {

// A progress bar on a terminal; a line every 10% otherwise (logs, pipes).
class Progress {
 public:
  Progress() : terminal_(::isatty(STDERR_FILENO) == 1) {}
  void Show(const std::string& stage, double fraction, const std::string& detail) {
    fraction = std::clamp(fraction, 0.0, 1.0);
    if (terminal_) {
      constexpr int kWidth = 40;
      const int filled = static_cast<int>(fraction * kWidth);
      std::fprintf(stderr, "\r%-9s [%s%s] %5.1f%% %-30s", stage.c_str(), std::string(filled, '#').c_str(),
                   std::string(kWidth - filled, ' ').c_str(), 100 * fraction, detail.c_str());
      std::fflush(stderr);
      return;
    }
    const int decile = static_cast<int>(fraction * 10);
    if (stage != stage_ || decile > decile_) {
      std::fprintf(stderr, "%s: %3d%% %s\n", stage.c_str(), decile * 10, detail.c_str());
      stage_ = stage;
      decile_ = decile;
    }
  }
  void Done() {
    if (terminal_) std::fprintf(stderr, "\n");
    stage_.clear();
    decile_ = -1;
  }

 private:
  bool terminal_;
  std::string stage_;
  int decile_ = -1;
};

bool IsImage(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  for (const char* known : {".png", ".jpg", ".jpeg", ".pgm", ".ppm", ".bmp", ".tif", ".tiff"}) {
    if (ext == known) return true;
  }
  return false;
}

bool IsDescriptorFile(const fs::path& path) {
  std::string name = path.filename().string();
  for (const char* known :
       {".yml", ".yaml", ".xml", ".json", ".yml.gz", ".yaml.gz", ".xml.gz", ".json.gz", ".u8"}) {
    const std::string suffix = known;
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      return true;
  }
  return false;
}

cv::Mat ToBytes(const cv::Mat& descriptors, const fs::path& source) {
  if (descriptors.empty()) return cv::Mat(0, 128, CV_8U);
  if (descriptors.cols != 128 || (descriptors.type() != CV_8U && descriptors.type() != CV_32F)) {
    throw std::runtime_error(source.string() + ": descriptors must be N x 128 CV_8U or CV_32F");
  }
  if (descriptors.type() == CV_8U) return descriptors;
  double low = 0, high = 0;
  cv::minMaxLoc(descriptors, &low, &high);
  if (low < 0) throw std::runtime_error(source.string() + ": negative descriptor values");
  if (high <= 1.0) return SiftDescriptorsToBytes(descriptors);  // unit-norm SIFT
  if (high > 255) throw std::runtime_error(source.string() + ": descriptor values above 255");
  cv::Mat bytes;
  descriptors.convertTo(bytes, CV_8U);
  return bytes;
}

cv::Mat ReadDescriptorFile(const fs::path& path) {
  if (path.extension() == ".u8") {
    const std::string bytes = robotd::ReadWholeFile(path);
    if (bytes.size() % 128 != 0)
      throw std::runtime_error(path.string() + ": size is not a multiple of 128 bytes");
    cv::Mat descriptors(static_cast<int>(bytes.size() / 128), 128, CV_8U);
    std::copy(bytes.begin(), bytes.end(), descriptors.ptr<char>());
    return descriptors;
  }
  cv::FileStorage storage(path.string(), cv::FileStorage::READ);
  if (!storage.isOpened()) throw std::runtime_error(path.string() + ": cannot open as OpenCV FileStorage");
  cv::Mat descriptors;
  storage["descriptors"] >> descriptors;
  if (descriptors.empty()) throw std::runtime_error(path.string() + ": no matrix named \"descriptors\"");
  return ToBytes(descriptors, path);
}

struct Input {
  fs::path path;
  bool image = false;
  std::string label;
};

std::vector<Input> CollectInputs(const std::vector<std::string>& arguments) {
  std::vector<Input> inputs;
  auto add = [&](const fs::path& path) {
    if (IsImage(path)) inputs.push_back({path, true, path.parent_path().filename().string()});
    if (IsDescriptorFile(path)) inputs.push_back({path, false, path.stem().string()});
  };
  for (const std::string& argument : arguments) {
    const fs::path path(argument);
    if (fs::is_directory(path)) {
      std::vector<fs::path> files;
      for (const auto& entry : fs::recursive_directory_iterator(path)) {
        if (entry.is_regular_file()) files.push_back(entry.path());
      }
      std::sort(files.begin(), files.end());  // the same tree for the same folder, always
      for (const fs::path& file : files) add(file);
    } else if (fs::is_regular_file(path)) {
      if (!IsImage(path) && !IsDescriptorFile(path))
        throw std::runtime_error(argument + ": neither an image nor a descriptor file");
      add(path);
    } else {
      throw std::runtime_error(argument + ": no such file or directory");
    }
  }
  return inputs;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Trains a vocabulary tree (hierarchical k-means, thesis ch. 6) from images or descriptor files"};
  std::vector<std::string> input_arguments;
  std::string output;
  std::string database_output;
  std::string detectors = "D";
  std::string centers = "uint8";
  VocabularyTrainingOptions options;
  FeatureOptions features;
  size_t max_descriptors = 0;
  app.add_option("inputs", input_arguments, "images, descriptor files or folders of them")->required();
  app.add_option("-o,--output", output, "tree file to write")->required();
  app.add_option("--database", database_output, "also write a database, one document per input");
  app.add_option("-k,--branch", options.shape.branch_factor, "branch factor k (thesis: 9 or 10)")
      ->capture_default_str()
      ->check(CLI::Range(2, 65535));
  app.add_option("-L,--depth", options.shape.depth, "depth L (thesis: 4)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--iterations", options.max_iterations, "k-means iterations per node at most")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", options.seed, "random seed of k-means++")->capture_default_str();
  app.add_option("-j,--threads", options.num_threads, "training threads, 0 = all cores")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--detectors", detectors,
                 "feature detectors for images, thesis labels joined by + (D, M, HA, HE, ...)")
      ->capture_default_str();
  app.add_option("--first-octave-scale", features.dog.first_octave_scale,
                 "DoG first octave relative to the image: 2 doubles it, 1 is the image's own resolution "
                 "(4x less CPU per frame; docs/features.md \"DoG speed\")")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 2.0));
  app.add_option("--max-descriptors", max_descriptors, "train on a random subset of this many (0 = all)")
      ->capture_default_str();
  app.add_option("--centers", centers, "centre storage")
      ->capture_default_str()
      ->check(CLI::IsMember({"uint8", "float"}));
  CLI11_PARSE(app, argc, argv);

  try {
    options.centers = centers == "uint8" ? CenterStorage::kUint8 : CenterStorage::kFloat32;
    const std::vector<DetectorKind> detector_kinds = ParseDetectorCombination(detectors);
    const std::vector<Input> inputs = CollectInputs(input_arguments);
    if (inputs.empty()) throw std::runtime_error("no images or descriptor files among the inputs");

    Progress progress;
    std::vector<cv::Mat> per_input;
    size_t total = 0;
    for (size_t i = 0; i < inputs.size(); ++i) {
      progress.Show("features", static_cast<double>(i) / inputs.size(), inputs[i].path.filename().string());
      cv::Mat descriptors;
      if (inputs[i].image) {
        const cv::Mat image = cv::imread(inputs[i].path.string(), cv::IMREAD_GRAYSCALE);
        if (image.empty()) throw std::runtime_error(inputs[i].path.string() + ": cannot read image");
        descriptors = SiftDescriptorsToBytes(DetectFeatures(image, detector_kinds, features).descriptors);
      } else {
        descriptors = ReadDescriptorFile(inputs[i].path);
      }
      total += static_cast<size_t>(descriptors.rows);
      per_input.push_back(descriptors);
    }
    progress.Show("features", 1.0, std::to_string(total) + " descriptors");
    progress.Done();
    if (total == 0) throw std::runtime_error("the inputs hold no descriptors");

    cv::Mat all;
    cv::vconcat(per_input, all);
    if (max_descriptors > 0 && total > max_descriptors) {
      std::vector<int> rows(total);
      std::iota(rows.begin(), rows.end(), 0);
      std::shuffle(rows.begin(), rows.end(), std::mt19937_64(options.seed));
      rows.resize(max_descriptors);
      std::sort(rows.begin(), rows.end());
      cv::Mat subset(static_cast<int>(max_descriptors), 128, CV_8U);
      for (size_t r = 0; r < rows.size(); ++r) all.row(rows[r]).copyTo(subset.row(static_cast<int>(r)));
      all = subset;
    }

    const auto start = std::chrono::steady_clock::now();
    VocabularyTree tree = TrainVocabularyTree(all, options, [&](const TrainingProgress& p) {
      progress.Show(
          "training", p.fraction,
          "level " + std::to_string(std::min(p.level + 1, p.depth)) + "/" + std::to_string(p.depth));
    });
    progress.Done();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // The tree records what it was trained on, so a recognizer refuses frames described otherwise;
    // descriptor files say nothing about their detector, so a tree from them records none.
    if (std::all_of(inputs.begin(), inputs.end(), [](const Input& input) { return input.image; })) {
      tree.set_detectors(detectors);
      tree.set_feature_options(features);
    }
    tree.Write(output);
    std::printf(
        "%s: %d x %d tree, %zu nodes, %zu leaves, trained on %d descriptors (detectors %s) in %.1f s\n",
        output.c_str(), options.shape.branch_factor, options.shape.depth, tree.node_count(),
        tree.leaf_count(), all.rows, tree.detectors().empty() ? "not recorded" : tree.detectors().c_str(),
        seconds);

    if (!database_output.empty()) {
      auto shared_tree = std::make_shared<const VocabularyTree>(tree);
      VocabularyDatabase database(shared_tree);
      for (size_t i = 0; i < inputs.size(); ++i) {
        progress.Show("database", static_cast<double>(i) / inputs.size(), inputs[i].label);
        database.AddDocument(per_input[i], inputs[i].label);
      }
      progress.Done();
      database.Build();
      database.Write(database_output);
      std::printf("%s: %zu documents in %zu classes\n", database_output.c_str(), database.document_count(),
                  database.classes().size());
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "\ntrain_vocabulary: %s\n", error.what());
    return 1;
  }
  return 0;
}
