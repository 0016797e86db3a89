#include "daemon/world_models.h"

#include <chrono>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>

#include "perception/sift_recognition/object_database.h"

namespace robotd {

std::vector<perception::LabelledImage> WorldModelImages(const drivers::sim::World& world, int max_side_px) {
  std::set<int> textures;
  for (const drivers::sim::Panel& panel : world.panels)
    if (!panel.look.repeat) textures.insert(panel.look.texture);
  for (const drivers::sim::Slab& slab : world.slabs)
    if (!slab.look.repeat) textures.insert(slab.look.texture);
  std::vector<perception::LabelledImage> images;
  for (int index : textures) {
    const drivers::sim::Texture& texture = world.textures[static_cast<size_t>(index)];
    if (texture.source.rfind("procedural", 0) == 0) continue;
    cv::Mat photo = cv::imread(texture.source, cv::IMREAD_COLOR);
    if (photo.empty()) continue;
    const int side = std::max(photo.cols, photo.rows);
    if (side > max_side_px) {
      const double factor = static_cast<double>(max_side_px) / side;
      cv::resize(photo, photo, cv::Size(), factor, factor, cv::INTER_AREA);
    }
    images.push_back({texture.name, photo});
  }
  return images;
}

WorldModelBuild BuildMissingWorldModels(const drivers::sim::World& world, const RecognitionOptions& options,
                                        const std::filesystem::path& data_dir, const StopRequested& stop) {
  const auto start = std::chrono::steady_clock::now();
  WorldModelBuild build;
  const std::filesystem::path objects_path = ModelPath(data_dir, options.objects);
  const std::filesystem::path tree_path = ModelPath(data_dir, options.vocabulary_tree);
  const std::filesystem::path database_path = ModelPath(data_dir, options.vocabulary_database);
  const bool need_sift = PolicyUses(options.policy, "sift") && !std::filesystem::exists(objects_path);
  const bool need_vt = PolicyUses(options.policy, "vt") &&
                       (!std::filesystem::exists(tree_path) || !std::filesystem::exists(database_path));
  if (!need_sift && !need_vt) return build;
  const std::vector<perception::LabelledImage> images = WorldModelImages(world);
  if (images.empty())
    throw std::runtime_error("the world " + world.source + " has no readable photographed poster to model");
  build.objects = images.size();
  // DoG at the image's own resolution (first octave 0) for both, so one extraction per frame serves
  // "both": 1/4 of the doubled octave's CPU at the same SIFT recall (docs/features.md "DoG speed";
  // the tree's in docs/vocabulary_tree.md "DoG first octave").
  const std::string detectors = "D";
  perception::FeatureOptions features;
  features.dog.first_octave_scale = 1;
  if (need_sift) {
    perception::SiftObjectDatabase database(detectors, features);
    for (const perception::LabelledImage& image : images) {
      ThrowIfCancelled(stop, "building the SIFT objects of " + world.name);
      database.AddObject(image.label, {perception::ModelImage{image.image, {}, {}}});
    }
    std::filesystem::create_directories(objects_path.parent_path());
    database.Save(objects_path);
    build.written.push_back(objects_path);
  }
  if (need_vt) {
    perception::VocabularyRecognizerTrainingOptions training;
    training.detectors = detectors;
    training.features = features;
    training.tree.num_threads = 1;  // in the background, beside recognition and navigation
    const perception::TrainedVocabularyRecognizer trained =
        perception::TrainVocabularyRecognizer(images, {}, training, stop);
    std::filesystem::create_directories(tree_path.parent_path());
    std::filesystem::create_directories(database_path.parent_path());
    trained.tree->Write(tree_path);
    trained.database->Write(database_path);
    build.written.push_back(tree_path);
    build.written.push_back(database_path);
  }
  build.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return build;
}

}  // namespace robotd
