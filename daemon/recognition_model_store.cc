#include "daemon/recognition_model_store.h"

#include <algorithm>
#include <chrono>

#include "core/logging.h"
#include "daemon/world_models.h"

namespace robotd {

RecognitionModelStore::RecognitionModelStore(RecognitionOptions options, std::filesystem::path data_dir,
                                             const drivers::sim::World* world)
    : options_(std::move(options)), data_dir_(std::move(data_dir)), world_(world) {
  options_.Check();
  if (!options_.enabled) state_ = "disabled";
}

RecognitionModelStore::~RecognitionModelStore() { Stop(); }

void RecognitionModelStore::Start() {
  if (!options_.enabled) return;
  loop_.Start([this] { Step(); });
}

void RecognitionModelStore::Stop() { loop_.Stop(); }

uint64_t RecognitionModelStore::RequestReload() {
  uint64_t wanted = 0;
  {
    std::lock_guard lock(mutex_);
    if (!options_.enabled) return generation_;
    requested_ = std::max(requested_, generation_ + 1);
    wanted = requested_;
  }
  loop_.Wake();
  return wanted;
}

std::shared_ptr<const RecognitionModels> RecognitionModelStore::Current() const {
  std::lock_guard lock(mutex_);
  return current_;
}

void RecognitionModelStore::Step() {
  uint64_t wanted = 0;
  bool build = false;
  {
    std::lock_guard lock(mutex_);
    if (requested_ <= generation_) {
      // Nothing asked for: wait for a reload request.
    } else {
      wanted = requested_;
      build = !built_ && world_ != nullptr && options_.build_from_world;
      built_ = true;
      state_ = build ? "building" : "loading";
    }
  }
  if (wanted == 0) {
    loop_.WaitFor(std::chrono::seconds(1));
    return;
  }
  auto log = Logger("recognition");
  std::string build_note;
  if (build) {
    try {
      const WorldModelBuild built =
          BuildMissingWorldModels(*world_, options_, data_dir_, [this] { return loop_.stop_requested(); });
      if (!built.written.empty()) {
        std::string files;
        for (const auto& path : built.written) files += (files.empty() ? "" : ", ") + path.string();
        build_note =
            "built " + files + " from " + std::to_string(built.objects) + " posters of " + world_->name;
        log->info("{} in {:.1f} s", build_note, built.seconds);
      }
    } catch (const Cancelled& cancelled) {
      // The daemon is stopping: nothing was written, the next start builds again.
      log->info("model build stopped: {}", cancelled.what());
      return;
    } catch (const std::exception& error) {
      build_note = std::string("building models from the world failed: ") + error.what();
      log->error("{}", build_note);
    }
  }
  LoadAndPublish(wanted, build_note);
}

std::vector<std::string> RecognitionModelStore::LoadBeforeStart() {
  {
    std::lock_guard lock(mutex_);
    built_ = true;  // required files are there or the daemon does not start: nothing to build
  }
  return LoadAndPublish(1, "")->errors;
}

std::shared_ptr<const RecognitionModels> RecognitionModelStore::LoadAndPublish(
    uint64_t wanted, const std::string& build_note) {
  auto log = Logger("recognition");
  auto models = std::make_shared<RecognitionModels>(LoadRecognitionModels(options_, data_dir_));
  if (models->Supports(options_.policy)) {
    size_t objects = models->objects ? models->objects->objects().size() : 0;
    size_t classes = models->vocabulary ? models->vocabulary->classes().size() : 0;
    log->info(
        "recognition models loaded (generation {}, policy {}): {} SIFT objects, {} vocabulary-tree classes",
        wanted, options_.policy, objects, classes);
    if (options_.policy == "both" && !models->SharesFeatures()) {
      const auto& tree_features = models->vocabulary->tree().feature_options();
      log->warn(
          "the object database and the vocabulary tree were extracted differently (detectors {} / {}, DoG "
          "first octave scale {} / {}): a frame that runs both extracts features twice; models the daemon "
          "built for a simulated world are rebuilt alike when their files are deleted",
          models->objects->detectors(), models->vocabulary->tree().detectors(),
          models->objects->feature_options().dog.first_octave_scale,
          tree_features ? fmt::format("{}", tree_features->dog.first_octave_scale) : std::string("unknown"));
    }
  } else {
    for (const std::string& error : models->errors) log->error("recognition model: {}", error);
    log->error(
        "recognition is off (policy {}) until the model files are fixed and reloaded (objects.reload or "
        "SIGHUP)",
        options_.policy);
  }
  std::lock_guard lock(mutex_);
  if (!build_note.empty()) build_note_ = build_note;
  state_ = models->Supports(options_.policy) ? "ready" : "off";
  current_ = models;
  generation_ = std::max(generation_, wanted);
  return models;
}

nlohmann::json RecognitionModelStore::Status() const {
  std::lock_guard lock(mutex_);
  nlohmann::json status{
      {"state", state_},
      {"policy", options_.policy},
      {"generation", generation_},
      {"requested_generation", requested_},
      {"files",
       {{"objects", ModelPath(data_dir_, options_.objects).string()},
        {"vocabulary_tree", ModelPath(data_dir_, options_.vocabulary_tree).string()},
        {"vocabulary_database", ModelPath(data_dir_, options_.vocabulary_database).string()}}}};
  nlohmann::json errors = nlohmann::json::array();
  if (current_) {
    for (const std::string& error : current_->errors) errors.push_back(error);
    status["sift_objects"] = current_->objects ? current_->objects->objects().size() : 0;
    status["vt_classes"] = current_->vocabulary ? current_->vocabulary->classes().size() : 0;
  }
  status["errors"] = errors;
  if (!build_note_.empty()) status["build"] = build_note_;
  return status;
}

nlohmann::json RecognitionModelStore::List() const {
  nlohmann::json list = Status();
  const std::shared_ptr<const RecognitionModels> models = Current();
  list["methods"] = models ? models->List() : nlohmann::json::object();
  return list;
}

}  // namespace robotd
