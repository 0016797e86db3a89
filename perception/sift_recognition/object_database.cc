#include "perception/sift_recognition/object_database.h"

#include <algorithm>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "core/binary_format.h"
#include "perception/features/detect_features.h"
#include "perception/features/feature_options_file.h"

namespace robotd::perception {
namespace {

constexpr char kDatabaseMagic[9] = "RDSIFTDB";
// 1: detectors + objects; 2: also the feature options the models were extracted with; 3: also
// DogOptions::first_octave_scale (files of versions 1-2 were extracted with the doubled octave, 2).
constexpr uint32_t kDatabaseFormatVersion = 3;

std::vector<cv::Point2f> BoxOutline(const cv::Rect& box) {
  const float x0 = static_cast<float>(box.x), y0 = static_cast<float>(box.y);
  const float x1 = static_cast<float>(box.x + box.width - 1), y1 = static_cast<float>(box.y + box.height - 1);
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

std::string NormalizedCombination(const std::string& detectors) {
  return FormatDetectorCombination(ParseDetectorCombination(detectors));
}

void WriteFeatures(BinaryWriter& writer, const FeatureSet& set) {
  writer.Put<uint64_t>(set.features.size());
  for (const Feature& feature : set.features) {
    writer.Put(feature.position.x);
    writer.Put(feature.position.y);
    writer.Put(feature.scale);
    writer.Put(feature.orientation_rad);
    for (int i = 0; i < 4; ++i) writer.Put(feature.shape.val[i]);
    writer.Put(static_cast<uint8_t>(feature.detector));
    writer.Put(feature.response);
  }
  CV_Assert(set.descriptors.isContinuous() && set.descriptors.cols == kSiftDimensions);
  writer.PutBytes(set.descriptors.data, set.descriptors.total() * sizeof(float));
}

FeatureSet ReadFeatures(BinaryReader& reader) {
  const uint64_t count = reader.Get<uint64_t>();
  // Each feature takes 37 bytes plus 512 of descriptor: a cheap bound before allocating.
  if (count > reader.remaining() / (37 + kSiftDimensions * sizeof(float)))
    reader.Fail("feature count exceeds file size");
  FeatureSet set;
  set.features.resize(count);
  for (Feature& feature : set.features) {
    feature.position.x = reader.Get<float>();
    feature.position.y = reader.Get<float>();
    feature.scale = reader.Get<float>();
    feature.orientation_rad = reader.Get<float>();
    for (int i = 0; i < 4; ++i) feature.shape.val[i] = reader.Get<float>();
    const uint8_t detector = reader.Get<uint8_t>();
    if (detector >= kDetectorKindCount) reader.Fail("unknown detector kind " + std::to_string(detector));
    feature.detector = static_cast<DetectorKind>(detector);
    feature.response = reader.Get<float>();
    if (!(feature.scale > 0)) reader.Fail("feature with non-positive scale");
  }
  set.descriptors = cv::Mat(static_cast<int>(count), kSiftDimensions, CV_32F);
  reader.GetBytes(set.descriptors.data, count * kSiftDimensions * sizeof(float));
  return set;
}

}  // namespace

ObjectView MakeObjectView(const ModelImage& model_image, const std::string& detectors,
                          const FeatureOptions& feature_options) {
  const cv::Mat& image = model_image.image;
  if (image.empty()) throw std::invalid_argument("MakeObjectView: empty model image");
  const cv::Rect whole(0, 0, image.cols, image.rows);
  cv::Rect region = whole;
  if (!model_image.mask.empty()) {
    if (model_image.mask.type() != CV_8UC1 || model_image.mask.size() != image.size())
      throw std::invalid_argument("MakeObjectView: the mask must be CV_8UC1 of the image's size");
    region = cv::boundingRect(model_image.mask);
    if (region.area() == 0) throw std::invalid_argument("MakeObjectView: the mask is empty");
  }
  if (model_image.box) {
    const cv::Rect box = *model_image.box & whole;
    if (box.area() == 0 || box != *model_image.box)
      throw std::invalid_argument("MakeObjectView: the box is empty or leaves the image");
    region = model_image.mask.empty() ? box : (region & box);
    if (region.area() == 0) throw std::invalid_argument("MakeObjectView: the box does not overlap the mask");
  }

  FeatureSet all = DetectFeatures(image, detectors, feature_options);
  ObjectView view;
  view.image_size = image.size();
  view.outline = BoxOutline(model_image.box ? *model_image.box : region);
  std::vector<int> kept;
  for (size_t i = 0; i < all.features.size(); ++i) {
    const cv::Point2f p = all.features[i].position;
    const cv::Point pixel(cvRound(p.x), cvRound(p.y));
    if (!region.contains(pixel)) continue;
    if (!model_image.mask.empty() && model_image.mask.at<uint8_t>(pixel) == 0) continue;
    kept.push_back(static_cast<int>(i));
  }
  view.features.descriptors = cv::Mat(static_cast<int>(kept.size()), kSiftDimensions, CV_32F);
  for (size_t row = 0; row < kept.size(); ++row) {
    view.features.features.push_back(all.features[kept[row]]);
    all.descriptors.row(kept[row]).copyTo(view.features.descriptors.row(static_cast<int>(row)));
  }
  return view;
}

SiftObjectDatabase::SiftObjectDatabase(std::string detectors, FeatureOptions feature_options)
    : detectors_(NormalizedCombination(detectors)), feature_options_(feature_options) {
  feature_options_.Check();
}

const ObjectModel& SiftObjectDatabase::AddObject(const std::string& name,
                                                 const std::vector<ModelImage>& images) {
  if (images.empty())
    throw std::invalid_argument("SiftObjectDatabase::AddObject(\"" + name + "\"): no model image");
  ObjectModel model;
  model.name = name;
  for (const ModelImage& image : images)
    model.views.push_back(MakeObjectView(image, detectors_, feature_options_));
  return AddObject(std::move(model));
}

const ObjectModel& SiftObjectDatabase::AddObject(ObjectModel model) {
  const std::string where = "SiftObjectDatabase::AddObject(\"" + model.name + "\")";
  if (model.name.empty()) throw std::invalid_argument("SiftObjectDatabase::AddObject: empty object name");
  if (FindObject(model.name) != nullptr)
    throw std::invalid_argument(where + ": an object of that name exists");
  size_t features = 0;
  for (const ObjectView& view : model.views) {
    if (view.outline.size() < 3)
      throw std::invalid_argument(where + ": a view's outline has fewer than 3 corners");
    if (view.features.descriptors.rows != static_cast<int>(view.features.size()) ||
        view.features.descriptors.type() != CV_32F || view.features.descriptors.cols != kSiftDimensions)
      throw std::invalid_argument(where + ": descriptors do not match the features");
    features += view.features.size();
  }
  if (features == 0) throw std::invalid_argument(where + ": no features inside the model outline");
  objects_.push_back(std::move(model));
  ++revision_;
  return objects_.back();
}

bool SiftObjectDatabase::RemoveObject(const std::string& name) {
  const auto it =
      std::find_if(objects_.begin(), objects_.end(), [&](const ObjectModel& m) { return m.name == name; });
  if (it == objects_.end()) return false;
  objects_.erase(it);
  ++revision_;
  return true;
}

std::vector<std::string> SiftObjectDatabase::ObjectNames() const {
  std::vector<std::string> names;
  for (const ObjectModel& model : objects_) names.push_back(model.name);
  return names;
}

const ObjectModel* SiftObjectDatabase::FindObject(const std::string& name) const {
  for (const ObjectModel& model : objects_)
    if (model.name == name) return &model;
  return nullptr;
}

size_t SiftObjectDatabase::FeatureCount() const {
  size_t count = 0;
  for (const ObjectModel& model : objects_)
    for (const ObjectView& view : model.views) count += view.features.size();
  return count;
}

void SiftObjectDatabase::Save(const std::filesystem::path& path) const {
  BinaryWriter writer;
  writer.PutString(detectors_);
  WriteFeatureOptions(writer, feature_options_);
  writer.Put<uint64_t>(objects_.size());
  for (const ObjectModel& model : objects_) {
    writer.PutString(model.name);
    writer.Put<uint64_t>(model.views.size());
    for (const ObjectView& view : model.views) {
      writer.Put<int32_t>(view.image_size.width);
      writer.Put<int32_t>(view.image_size.height);
      writer.Put<uint64_t>(view.outline.size());
      for (const cv::Point2f& corner : view.outline) {
        writer.Put(corner.x);
        writer.Put(corner.y);
      }
      WriteFeatures(writer, view.features);
    }
  }
  WriteContainer(path, std::string_view(kDatabaseMagic, 8), kDatabaseFormatVersion, writer.bytes());
}

SiftObjectDatabase SiftObjectDatabase::Load(const std::filesystem::path& path) {
  uint32_t version = 0;
  const std::string payload =
      ReadContainer(path, std::string_view(kDatabaseMagic, 8), {1, 2, kDatabaseFormatVersion}, &version);
  BinaryReader reader(payload, path.string());
  std::string detectors = reader.GetString();
  // Version 1 did not record the options; those files were written with the defaults of then.
  const FeatureOptions feature_options = version >= 2
                                            ? ReadFeatureOptions(reader, /*with_first_octave_scale=*/version >= 3)
                                            : FeatureOptionsBeforeFirstOctaveWasStored();
  std::optional<SiftObjectDatabase> database;
  try {
    database.emplace(detectors, feature_options);
  } catch (const std::invalid_argument& error) {
    reader.Fail(std::string("bad detector combination: ") + error.what());
  }
  const uint64_t object_count = reader.Get<uint64_t>();
  if (object_count > reader.remaining()) reader.Fail("object count exceeds file size");
  for (uint64_t i = 0; i < object_count; ++i) {
    ObjectModel model;
    model.name = reader.GetString();
    const uint64_t view_count = reader.Get<uint64_t>();
    if (view_count > reader.remaining()) reader.Fail("view count exceeds file size");
    for (uint64_t v = 0; v < view_count; ++v) {
      ObjectView view;
      view.image_size.width = reader.Get<int32_t>();
      view.image_size.height = reader.Get<int32_t>();
      const uint64_t corners = reader.Get<uint64_t>();
      if (corners > reader.remaining() / 8) reader.Fail("outline length exceeds file size");
      for (uint64_t c = 0; c < corners; ++c) {
        const float x = reader.Get<float>();
        view.outline.emplace_back(x, reader.Get<float>());
      }
      view.features = ReadFeatures(reader);
      model.views.push_back(std::move(view));
    }
    try {
      database->AddObject(std::move(model));
    } catch (const std::invalid_argument& error) {
      reader.Fail(error.what());
    }
  }
  if (reader.remaining() != 0) reader.Fail("trailing bytes after the last object");
  return std::move(*database);
}

}  // namespace robotd::perception
