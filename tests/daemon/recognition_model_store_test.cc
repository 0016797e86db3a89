// The recognition model store's first-start build from the simulated world's posters: a daemon
// that stops while it runs does not wait for it (the build is cancelled between posters and
// inside the vocabulary tree's training) and leaves no model file behind, so the next start
// builds again.
#include "daemon/recognition_model_store.h"

#include <gtest/gtest.h>

#include <chrono>
#include <opencv2/core/utility.hpp>
#include <thread>

#include "daemon/world_models.h"
#include "drivers/sim/world_file.h"
#include "support/temp_dir.h"

namespace robotd {
namespace recognition_model_store_test {

drivers::sim::World DefaultWorld() {
  return drivers::sim::LoadWorld(std::filesystem::path(ROBOTD_SOURCE_DIR) / "config/worlds/multi_room.toml");
}

TEST(RecognitionModelStore, StoppingDuringTheFirstStartBuildReturnsPromptlyAndWritesNoFile) {
  cv::setNumThreads(1);  // as the daemon runs OpenCV; keeps TSan off TBB's uninstrumented hand-offs
  const drivers::sim::World world = DefaultWorld();
  test_support::TempDir dir;
  RecognitionOptions options;
  options.policy = "both";  // the SIFT objects and the vocabulary tree: the longest build
  RecognitionModelStore store(options, dir.path(), &world);
  store.Start();
  // Let the build start (the state says so), then stop as a shutting-down daemon does.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (store.Status()["state"] != "building" && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_EQ(store.Status()["state"], "building");
  const auto stop_started = std::chrono::steady_clock::now();
  store.Stop();
  const double stop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - stop_started).count();
  // One poster's SIFT model is the longest uninterrupted part (tens of ms in release; a whole
  // build takes seconds). 5 s leaves room for a sanitizer build.
  EXPECT_LT(stop_s, 5.0);
  EXPECT_FALSE(std::filesystem::exists(dir / "objects.rdb"));
  EXPECT_FALSE(std::filesystem::exists(dir / "objects.vt"));
  EXPECT_FALSE(std::filesystem::exists(dir / "objects.vtdb"));
  EXPECT_EQ(store.Current(), nullptr);
}

TEST(RecognitionModelStore, ABuildIsAskedBetweenPostersAndACancelledOneThrowsAndWritesNothing) {
  cv::setNumThreads(1);  // as the daemon runs OpenCV; keeps TSan off TBB's uninstrumented hand-offs
  const drivers::sim::World world = DefaultWorld();
  test_support::TempDir dir;
  RecognitionOptions options;
  options.policy = "sift";
  int asked = 0;
  EXPECT_THROW(BuildMissingWorldModels(world, options, dir.path(), [&] { return ++asked > 3; }), Cancelled);
  EXPECT_EQ(asked, 4);  // asked once per poster until it said stop
  EXPECT_FALSE(std::filesystem::exists(dir / "objects.rdb"));
}

}  // namespace recognition_model_store_test
}  // namespace robotd
