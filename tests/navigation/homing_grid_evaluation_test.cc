#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "navigation/homing_evaluation/grid_database.h"
#include "navigation/homing_evaluation/grid_homing_score.h"
#include "navigation/support/synthetic_landmarks.h"
#include "navigation/unwrapped_panorama.h"

namespace robotd::navigation {
namespace homing_grid_evaluation_test {

class TempFolder {
 public:
  TempFolder() {
    path_ = std::filesystem::temp_directory_path() /
            ("robotd_homing_grid_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempFolder() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

void Write(const std::filesystem::path& file, const std::string& text) { std::ofstream(file) << text; }

TEST(HomingGridEvaluation, ReadsATinyBobImageDatabase) {
  TempFolder folder;
  cv::imwrite((folder.path() / "image_00000_00000_00000.png").string(),
              cv::Mat(150, 720, CV_8UC3, cv::Scalar(90)));
  Write(folder.path() / "database_entries.csv",
        "X [mm], Y [mm], Z [mm], Heading [degrees], Filename, Grid X, Grid Y, Grid Z\n"
        "0.0, 0.0, 0.0, 0.0, image_00000_00000_00000.png, 0, 0, 0\n"
        "300.0, 0.0, 0.0, 90.0, image_00001_00000_00000.png, 1, 0, 0\n"
        "\n"
        "0.0, 300.0, 0.0, -45.5, image_00000_00001_00000.png, 0, 1, 0\n");
  {
    cv::FileStorage storage((folder.path() / "database_metadata.yaml").string(), cv::FileStorage::WRITE);
    storage << "metadata"
            << "{"
            << "camera"
            << "{"
            << "name"
            << "gantry"
            << "resolution"
            << "[" << 720 << 150 << "]"
            << "isPanoramic" << 1 << "}"
            << "needsUnwrapping" << 0 << "isRoute" << 0 << "}";
  }
  const GridDatabase database = ReadBobImageDatabase(folder.path());
  ASSERT_EQ(database.panoramas.size(), 3u);
  EXPECT_EQ(database.resolution, cv::Size(720, 150));
  EXPECT_FALSE(database.needs_unwrapping);
  EXPECT_NEAR(database.panoramas[1].position_m.x, 0.3, 1e-12);
  EXPECT_NEAR(database.panoramas[1].heading_rad, M_PI / 2, 1e-12);
  EXPECT_NEAR(database.panoramas[2].position_m.y, 0.3, 1e-12);
  EXPECT_NEAR(database.panoramas[2].heading_rad, -45.5 * M_PI / 180, 1e-12);
  EXPECT_EQ(database.panoramas[1].label, "1,0");
  EXPECT_EQ(database.panoramas[0].image_file, folder.path() / "image_00000_00000_00000.png");
  EXPECT_TRUE(std::filesystem::exists(database.panoramas[0].image_file));

  // A broken number is reported with the file and line; a route database is refused.
  Write(folder.path() / "database_entries.csv",
        "X [mm], Y [mm], Z [mm], Heading [degrees], Filename, Grid X, Grid Y, Grid Z\n0.0, abc, 0, 0, a.png, "
        "0, 0, 0\n");
  try {
    ReadBobImageDatabase(folder.path());
    FAIL();
  } catch (const FileError& error) {
    EXPECT_NE(std::string(error.what()).find("database_entries.csv:2: Y [mm]"), std::string::npos)
        << error.what();
  }
  Write(folder.path() / "database_entries.csv", "X [mm], Y [mm], Filename\n0, 0, a.png\n");
  EXPECT_THROW(ReadBobImageDatabase(folder.path()), FileError);  // no Heading column
  {
    cv::FileStorage storage((folder.path() / "database_metadata.yaml").string(), cv::FileStorage::WRITE);
    storage << "metadata"
            << "{"
            << "isRoute" << 1 << "}";
  }
  EXPECT_THROW(ReadBobImageDatabase(folder.path()), FileError);
  EXPECT_THROW(ReadBobImageDatabase(folder.path() / "missing"), FileError);
}

TEST(HomingGridEvaluation, ReadsAPlainCsv) {
  TempFolder folder;
  Write(folder.path() / "grid.csv",
        "# recorded by hand\nfile, x_m, y_m, heading_deg\npano/a.png, 1.5, 2, 0\npano/b.png, -0.5, 0.25, "
        "180\n");
  const GridDatabase database = ReadPanoramaCsv(folder.path() / "grid.csv");
  ASSERT_EQ(database.panoramas.size(), 2u);
  EXPECT_EQ(database.panoramas[0].image_file, folder.path() / "pano/a.png");
  EXPECT_EQ(database.panoramas[1].position_m, cv::Point2d(-0.5, 0.25));
  EXPECT_NEAR(database.panoramas[1].heading_rad, M_PI, 1e-12);
  EXPECT_EQ(database.panoramas[1].label, "b");
  Write(folder.path() / "bad.csv", "a.png, 1, 2\n");
  EXPECT_THROW(ReadPanoramaCsv(folder.path() / "bad.csv"), FileError);
}

TEST(HomingGridEvaluation, AngularErrorAndScoreFollowEquations44And45) {
  EXPECT_NEAR(AngularErrorRad(0.1, -0.1), 0.2, 1e-12);
  EXPECT_NEAR(AngularErrorRad(M_PI - 0.1, -M_PI + 0.1), 0.2, 1e-12);  // across the +-180 seam
  EXPECT_NEAR(AngularErrorRad(0, M_PI), M_PI, 1e-12);

  // Landmarks on the walls of a square room; a 3x3 grid of panoramas at constant heading.
  const auto landmarks = test_support::LandmarksOnWalls(4.0, 4.0, 800, 9);
  std::vector<GridAlv> grid;
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) {
      const drivers::Pose2D pose{1.0 + i, 1.0 + j, 0.3};
      grid.push_back({{pose.x_m, pose.y_m},
                      pose.theta_rad,
                      ComputeAlv(test_support::SignatureSeenFrom(landmarks, pose), {})});
    }
  }
  const std::vector<GridHomeVector> vectors = HomeVectorsOnGrid(grid);
  ASSERT_EQ(vectors.size(), 72u);  // n (n - 1)
  const GridHomingScore score = ScoreHomingGrid(vectors, 9);
  EXPECT_LT(score.mean_deg, 15);
  EXPECT_NEAR(score.score, 1 - score.mean_deg / 180, 1e-12);  // eq. 4.5
  EXPECT_GT(score.below_90, 0.99);
  EXPECT_GE(score.best_home, 0);
  EXPECT_LE(score.best_home_mean_deg, score.mean_deg);
  // Antisymmetry: a -> b and b -> a have the same error (ch. 4.3.2).
  for (const GridHomeVector& v : vectors) {
    for (const GridHomeVector& w : vectors) {
      if (w.current == v.home && w.home == v.current) {
        EXPECT_NEAR(v.error_rad, w.error_rad, 1e-9);
      }
    }
  }

  // Hand-made errors: 0, 90, 180 and 30 degrees.
  std::vector<GridHomeVector> made(4);
  const double errors_deg[] = {0, 90, 180, 30};
  for (int k = 0; k < 4; ++k) {
    made[k].home = k < 2 ? 0 : 1;
    made[k].current = k < 2 ? 1 : 0;
    made[k].error_rad = errors_deg[k] * M_PI / 180;
  }
  const GridHomingScore by_hand = ScoreHomingGrid(made, 2);
  EXPECT_NEAR(by_hand.mean_deg, 75, 1e-9);
  EXPECT_NEAR(by_hand.median_deg, 60, 1e-9);
  EXPECT_NEAR(by_hand.score, 1 - 300.0 / (180 * 4), 1e-12);
  EXPECT_NEAR(by_hand.below_90, 0.75, 1e-12);
  EXPECT_NEAR(by_hand.below_10, 0.25, 1e-12);
  EXPECT_EQ(by_hand.best_home, 0);
}

TEST(HomingGridEvaluation, UnwrappedPanoramaFeaturesGetBearingsAcrossTheSeam) {
  // Dark blobs on a light 720 x 150 panorama: MSER finds each once, at the bearing of its column.
  cv::Mat image(150, 720, CV_8UC1, cv::Scalar(220));
  cv::circle(image, {180, 75}, 9, cv::Scalar(20), cv::FILLED);  // 90 degrees left of forward
  cv::circle(image, {540, 40}, 9, cv::Scalar(20), cv::FILLED);  // 90 degrees right, above the horizon
  cv::circle(image, {1, 100}, 9, cv::Scalar(20), cv::FILLED);   // straddles the seam: behind
  UnwrappedFeatureOptions options;
  options.detectors = "M";
  UnwrappedPanoramaGeometry geometry;
  geometry.vertical = UnwrappedPanoramaGeometry::Vertical::kEquirectangular;
  const PlaceSignature signature = SignatureFromUnwrappedPanorama(image, geometry, options);
  auto count_near = [&](double bearing_deg, double elevation_deg) {
    int count = 0;
    for (const PlaceFeature& f : signature.features) {
      if (std::abs(WrapAngle(f.bearing_rad - bearing_deg * M_PI / 180)) < 3 * M_PI / 180 &&
          std::abs(f.elevation_rad - elevation_deg * M_PI / 180) < 3 * M_PI / 180) {
        ++count;
      }
    }
    return count;
  };
  EXPECT_GE(count_near(90, 0), 1);
  EXPECT_GE(count_near(-90, 17.5), 1);  // 35 rows above the centre at 2 px per degree
  EXPECT_GE(count_near(179.5, -12.5), 1);
  EXPECT_EQ(static_cast<size_t>(signature.descriptors.rows), signature.size());
  // The seam blob is not found twice (once in each copy of the wrap margin).
  int seam = 0;
  for (const PlaceFeature& f : signature.features)
    seam += std::abs(std::abs(f.bearing_rad) - M_PI) < 5 * M_PI / 180;
  EXPECT_EQ(seam, count_near(179.5, -12.5));
  EXPECT_LT(signature.size(), 12u);
}

}  // namespace homing_grid_evaluation_test
}  // namespace robotd::navigation
