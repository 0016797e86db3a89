#pragma once
// The recognition models the daemon runs on, and their life: loaded on the model thread at start
// (after building what is missing from the simulated world's posters, when configured), replaced
// as a whole on `objects.reload` or SIGHUP without stopping recognition (frames in flight finish
// on the set they started with), reported in `status` and `objects.list`. A missing or corrupt
// file is never fatal: it is named in the status and the log, and recognition stays off until a
// reload finds good files.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/loop_thread.h"
#include "daemon/recognition_models.h"
#include "drivers/sim/world.h"

namespace robotd {

class RecognitionModelStore {
 public:
  // `world`: the simulated world to build missing models from (null on real hardware); it must
  // outlive the store.
  RecognitionModelStore(RecognitionOptions options, std::filesystem::path data_dir,
                        const drivers::sim::World* world);
  ~RecognitionModelStore();
  RecognitionModelStore(const RecognitionModelStore&) = delete;
  RecognitionModelStore& operator=(const RecognitionModelStore&) = delete;

  // Starts the model thread, which loads (and first builds) the models in the background.
  void Start();
  // For `[recognition] models_required`: loads the first generation now, on the caller's thread
  // and without building anything, so that start-up can refuse a missing or corrupt file; the
  // model thread then has nothing to load until a reload. Returns the files' errors. Call
  // before Start().
  std::vector<std::string> LoadBeforeStart();
  void Stop();
  // Asks for the files to be read again; returns the generation that will hold them (the result
  // shows in Status() once `generation` reaches it).
  uint64_t RequestReload();
  // The models in use; null until the first load finished or when disabled. Thread-safe.
  std::shared_ptr<const RecognitionModels> Current() const;
  const RecognitionOptions& options() const { return options_; }

  // state ("disabled", "building", "loading", "ready", "off"), generation, errors, counts.
  nlohmann::json Status() const;
  // objects.list: Status() plus the objects per method.
  nlohmann::json List() const;

 private:
  void Step();
  // Loads the files (no build), makes them current as `generation`, logs what loaded or why not.
  std::shared_ptr<const RecognitionModels> LoadAndPublish(uint64_t generation, const std::string& build_note);

  const RecognitionOptions options_;
  const std::filesystem::path data_dir_;
  const drivers::sim::World* world_;
  mutable std::mutex mutex_;
  std::shared_ptr<const RecognitionModels> current_;  // guarded by mutex_
  std::string state_ = "loading";
  std::string build_note_;   // what the last world build did
  uint64_t requested_ = 1;   // generation asked for; the first load is generation 1
  uint64_t generation_ = 0;  // generation loaded
  bool built_ = false;       // the world build ran (once per process)
  LoopThread loop_{"models"};
};

}  // namespace robotd
