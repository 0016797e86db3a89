#include "perception/evaluation/annotated_sequence.h"

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"

namespace robotd::perception {
namespace {

using nlohmann::json;

constexpr int kSequenceFormatVersion = 1;

json ConditionsToJson(const ImageConditions& c) {
  return json{{"blurred", c.blurred}, {"occluded", c.occluded}, {"illumination", c.illumination}};
}

ImageConditions ConditionsFromJson(const json& j) {
  ImageConditions c;
  if (j.is_null()) return c;
  c.blurred = j.value("blurred", false);
  c.occluded = j.value("occluded", false);
  c.illumination = j.value("illumination", false);
  return c;
}

}  // namespace

const SequenceObject* AnnotatedSequence::FindObject(const std::string& object_name) const {
  for (const SequenceObject& object : objects)
    if (object.name == object_name) return &object;
  return nullptr;
}

AnnotatedSequence ReadAnnotatedSequence(const std::filesystem::path& file) {
  const std::string text = ReadWholeFile(file);
  const std::string where = file.string();
  AnnotatedSequence sequence;
  sequence.base_dir = file.parent_path();
  std::string field = "(document)";
  try {
    const json root = json::parse(text);
    field = "format_version";
    const int version = root.at("format_version").get<int>();
    if (version != kSequenceFormatVersion)
      throw SequenceFormatError(where + ": format_version " + std::to_string(version) +
                                " is not supported (expected " + std::to_string(kSequenceFormatVersion) +
                                ")");
    field = "name";
    sequence.name = root.value("name", file.stem().string());
    for (size_t i = 0; i < root.at("objects").size(); ++i) {
      field = "objects[" + std::to_string(i) + "]";
      const json& o = root.at("objects")[i];
      SequenceObject object;
      object.name = o.at("name").get<std::string>();
      object.model_images = o.value("model_images", std::vector<std::string>{});
      object.category = o.value("category", std::string("textured"));
      if (object.name.empty()) throw SequenceFormatError(where + ": " + field + ".name is empty");
      sequence.objects.push_back(std::move(object));
    }
    for (size_t i = 0; i < root.at("frames").size(); ++i) {
      field = "frames[" + std::to_string(i) + "]";
      const json& f = root.at("frames")[i];
      AnnotatedFrame frame;
      frame.image = f.at("image").get<std::string>();
      frame.sequence = f.value("sequence", static_cast<uint64_t>(i));
      frame.conditions = ConditionsFromJson(f.value("conditions", json()));
      const json objects = f.value("objects", json::array());
      for (size_t k = 0; k < objects.size(); ++k) {
        field = "frames[" + std::to_string(i) + "].objects[" + std::to_string(k) + "]";
        const json& g = objects[k];
        GroundTruthObject truth;
        truth.object = g.at("object").get<std::string>();
        const std::vector<double> box = g.at("box").get<std::vector<double>>();
        if (box.size() != 4 || !(box[2] > 0) || !(box[3] > 0))
          throw SequenceFormatError(where + ": " + field +
                                    ".box must be [x, y, width, height] with positive size");
        truth.box = cv::Rect2d(box[0], box[1], box[2], box[3]);
        truth.conditions = ConditionsFromJson(g.value("conditions", json()));
        truth.ignore = g.value("ignore", false);
        if (sequence.FindObject(truth.object) == nullptr)
          throw SequenceFormatError(where + ": " + field + ".object \"" + truth.object +
                                    "\" is not in objects");
        frame.objects.push_back(std::move(truth));
      }
      sequence.frames.push_back(std::move(frame));
    }
  } catch (const SequenceFormatError&) {
    throw;
  } catch (const json::exception& error) {
    throw SequenceFormatError(where + ": " + field + ": " + error.what());
  }
  return sequence;
}

void WriteAnnotatedSequence(const std::filesystem::path& file, const AnnotatedSequence& sequence) {
  json root;
  root["format_version"] = kSequenceFormatVersion;
  root["name"] = sequence.name;
  root["objects"] = json::array();
  for (const SequenceObject& object : sequence.objects)
    root["objects"].push_back(
        {{"name", object.name}, {"model_images", object.model_images}, {"category", object.category}});
  root["frames"] = json::array();
  for (const AnnotatedFrame& frame : sequence.frames) {
    json f{{"image", frame.image},
           {"sequence", frame.sequence},
           {"conditions", ConditionsToJson(frame.conditions)}};
    f["objects"] = json::array();
    for (const GroundTruthObject& truth : frame.objects)
      f["objects"].push_back({{"object", truth.object},
                              {"box", {truth.box.x, truth.box.y, truth.box.width, truth.box.height}},
                              {"conditions", ConditionsToJson(truth.conditions)},
                              {"ignore", truth.ignore}});
    root["frames"].push_back(std::move(f));
  }
  WriteFileAtomically(file, root.dump(1) + "\n");
}

}  // namespace robotd::perception
