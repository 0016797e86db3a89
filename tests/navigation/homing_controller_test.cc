#include "navigation/homing_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "navigation/support/synthetic_landmarks.h"

namespace robotd::navigation {
namespace homing_controller_test {

using test_support::Landmark;
using test_support::LandmarksOnWalls;
using test_support::SignatureSeenFrom;

// Executes an action on an ideal base (odometry = truth).
drivers::Pose2D Execute(drivers::Pose2D pose, const HomingAction& action) {
  if (action.kind == HomingActionKind::kTurn) {
    pose.theta_rad = WrapAngle(pose.theta_rad + action.turn_rad);
  } else if (action.kind == HomingActionKind::kMove) {
    pose.theta_rad = WrapAngle(pose.theta_rad + action.direction_rad);
    pose.x_m += action.distance_m * std::cos(pose.theta_rad);
    pose.y_m += action.distance_m * std::sin(pose.theta_rad);
  }
  return pose;
}

struct HomingRun {
  HomingAction last;
  drivers::Pose2D pose;
  int steps = 0;
};

// Homes in the synthetic square room from `start` to `home` with the given alignment source.
HomingRun HomeInRoom(const std::vector<Landmark>& landmarks, drivers::Pose2D start, drivers::Pose2D home,
                     AlignmentSource source, HomingOptions options = {},
                     HomingController::ArrivalCheck check = {}) {
  HomingController controller(MakeHomeAlv(SignatureSeenFrom(landmarks, home), home.theta_rad, options.alv),
                              options, std::move(check));
  HomingRun run;
  run.pose = start;
  for (int i = 0; i < 5000; ++i) {
    const PlaceSignature seen = SignatureSeenFrom(landmarks, run.pose);
    HomingObservation observation;
    observation.signature = &seen;
    observation.alignment.source = source;
    observation.alignment.yaw_rad = source == AlignmentSource::kHeading
                                        ? run.pose.theta_rad
                                        : WrapAngle(run.pose.theta_rad - home.theta_rad);
    observation.odometry = run.pose;
    run.last = controller.Step(observation);
    EXPECT_EQ(run.last.alignment, source);
    ++run.steps;
    if (run.last.finished()) break;
    run.pose = Execute(run.pose, run.last);
  }
  return run;
}

TEST(HomingController, HomesInASquareRoomByCompassAndByVisualCompass) {
  const std::vector<Landmark> landmarks = LandmarksOnWalls(4.0, 3.4, 600, 5);
  const drivers::Pose2D home{1.2, 1.0, 0.4};
  for (AlignmentSource source : {AlignmentSource::kHeading, AlignmentSource::kVisualCompass}) {
    for (drivers::Pose2D start :
         {drivers::Pose2D{3.4, 2.8, 2.0}, drivers::Pose2D{0.5, 2.9, -1.0}, drivers::Pose2D{3.5, 0.5, 3.0}}) {
      const HomingRun run = HomeInRoom(landmarks, start, home, source);
      ASSERT_EQ(run.last.kind, HomingActionKind::kArrived) << run.last.message;
      EXPECT_LT(std::hypot(run.pose.x_m - home.x_m, run.pose.y_m - home.y_m), 0.25)
          << AlignmentSourceName(source) << " from " << start.x_m << ", " << start.y_m;
      EXPECT_LT(run.steps, 100);
    }
  }
}

TEST(HomingController, ArrivalWaitsForTheLocalizationCheck) {
  const std::vector<Landmark> landmarks = LandmarksOnWalls(4.0, 3.4, 600, 5);
  const drivers::Pose2D home{2.0, 1.7, 0};
  int checks = 0;
  const HomingRun run = HomeInRoom(landmarks, {3.5, 3.0, 0}, home, AlignmentSource::kHeading, {},
                                   [&](const PlaceSignature&) { return ++checks >= 3; });
  EXPECT_EQ(run.last.kind, HomingActionKind::kArrived);
  EXPECT_EQ(checks, 3);  // two refusals made it keep homing
}

TEST(HomingController, StepCapFails) {
  const std::vector<Landmark> landmarks = LandmarksOnWalls(4.0, 3.4, 300, 5);
  HomingOptions options;
  options.max_steps = 4;
  const HomingRun run =
      HomeInRoom(landmarks, {3.5, 3.0, 0}, {0.5, 0.5, 0}, AlignmentSource::kHeading, options);
  EXPECT_EQ(run.last.kind, HomingActionKind::kFailed);
  EXPECT_EQ(run.last.limit, HomingLimit::kMaxSteps);
  EXPECT_EQ(run.steps, 5);
}

// Two panoramas of the synthetic room: home at (1, 1), the robot at (3, 3).
struct TwoPlaces {
  std::vector<Landmark> landmarks = LandmarksOnWalls(4.0, 3.4, 300, 5);
  PlaceSignature home = SignatureSeenFrom(landmarks, {1, 1, 0});
  PlaceSignature away = SignatureSeenFrom(landmarks, {3, 3, 0});

  // A controller homing to `home` (the home ALV unrotated, default ALV options).
  HomingController Controller(const HomingOptions& options) const {
    return HomingController(MakeHomeAlv(home, 0, {}), options);
  }
};

HomingObservation Blind(drivers::Pose2D odometry, const PlaceSignature* signature = nullptr) {
  HomingObservation observation;
  observation.signature = signature;
  observation.odometry = odometry;
  return observation;
}

TEST(HomingController, PathLongerThanTenTimesTheStraightDistanceFails) {
  const TwoPlaces places;
  HomingOptions options;
  options.straight_distance_m = 1.0;
  HomingController controller = places.Controller(options);
  // Odometry going back and forth 1 m: 10 m of path allowed, the 11th metre fails.
  HomingAction action;
  int step = 0;
  for (; step < 30; ++step) {
    action = controller.Step(Blind({static_cast<double>(step % 2), 0, 0}, &places.away));
    if (action.finished()) break;
  }
  EXPECT_EQ(action.limit, HomingLimit::kPathTooLong) << action.message;
  EXPECT_EQ(step, 11);
  // Without a given straight distance the estimate is the farthest point from the start (>= the floor).
  options.straight_distance_m = 0;
  options.min_straight_distance_m = 0.5;
  HomingController estimated = places.Controller(options);
  for (step = 0; step < 30; ++step) {
    action = estimated.Step(Blind({0.5 * (step % 2), 0, 0}, &places.away));
    if (action.finished()) break;
  }
  EXPECT_EQ(action.limit, HomingLimit::kPathTooLong);
  EXPECT_EQ(step, 11);  // 0.5 m back and forth, 5 m allowed
}

TEST(HomingController, LostViewReusesThePreviousVectorThenFails) {
  const TwoPlaces places;
  HomingOptions options;
  options.alv.min_features = 10;
  HomingController controller(MakeHomeAlv(places.home, 0, options.alv), options);
  const HomingAction first = controller.Step(Blind({0, 0, 0}, &places.away));
  ASSERT_EQ(first.reason, MoveReason::kHomeVector);
  PlaceSignature few = places.away;
  few.features.resize(5);  // too few features: a lost view
  for (int i = 0; i < options.max_lost_views; ++i) {
    // The robot turned by 0.5 rad meanwhile; the reused direction is the same in the world.
    const HomingAction action = controller.Step(Blind({0, 0, 0.5}, &few));
    ASSERT_EQ(action.kind, HomingActionKind::kMove);
    EXPECT_EQ(action.reason, MoveReason::kLostViewPrevious);
    EXPECT_NEAR(WrapAngle(action.direction_rad + 0.5 - first.direction_rad), 0, 1e-9);
  }
  const HomingAction failed = controller.Step(Blind({0, 0, 0.5}, nullptr));
  EXPECT_EQ(failed.kind, HomingActionKind::kFailed);
  EXPECT_EQ(failed.limit, HomingLimit::kLostView);
  // Finished controllers keep answering the same.
  EXPECT_EQ(controller.Step(Blind({0, 0, 0}, &places.away)).limit, HomingLimit::kLostView);
}

TEST(HomingController, LostViewWithoutHistoryAndZeroVectorMoveRandomlyBySeed) {
  const TwoPlaces places;
  auto directions = [&](uint64_t seed) {
    HomingOptions options;
    options.seed = seed;
    // The localization check says "not home" at the home ALV itself, so the zero vector of an
    // identical panorama must be answered by a random move (ch. 4.1).
    HomingController controller(MakeHomeAlv(places.home, 0, {}), options,
                                [](const PlaceSignature&) { return false; });
    std::vector<double> result;
    HomingAction lost = controller.Step(Blind({0, 0, 0}, nullptr));
    EXPECT_EQ(lost.reason, MoveReason::kLostViewRandom);
    EXPECT_GT(lost.distance_m, 0);
    EXPECT_LE(lost.distance_m, options.random_step_m);
    result.push_back(lost.direction_rad);
    for (int i = 0; i < 3; ++i) {
      HomingAction zero = controller.Step(Blind({0, 0, 0}, &places.home));
      EXPECT_EQ(zero.reason, MoveReason::kZeroVector) << zero.message;
      result.push_back(zero.direction_rad);
    }
    return result;
  };
  EXPECT_EQ(directions(42), directions(42));
  EXPECT_NE(directions(42), directions(43));
}

TEST(HomingController, StallBacksOffTurnsDetoursAndGivesUpAfterBoundedRetries) {
  const TwoPlaces places;
  HomingOptions options;
  options.max_stall_retries = 2;
  HomingController controller = places.Controller(options);
  ASSERT_EQ(controller.Step(Blind({0, 0, 0}, &places.away)).reason, MoveReason::kHomeVector);
  for (int retry = 0; retry < options.max_stall_retries; ++retry) {
    HomingObservation stalled = Blind({0, 0, 0}, &places.away);
    stalled.stalled = true;
    const HomingAction back = controller.Step(stalled);
    EXPECT_EQ(back.reason, MoveReason::kBackOff);
    EXPECT_DOUBLE_EQ(back.distance_m, -options.back_off_m);
    EXPECT_DOUBLE_EQ(back.direction_rad, 0);
    const HomingAction turn = controller.Step(Blind({0, 0, 0}, &places.away));
    EXPECT_EQ(turn.kind, HomingActionKind::kTurn);
    EXPECT_DOUBLE_EQ(std::abs(turn.turn_rad), options.stall_turn_rad);
    const HomingAction detour = controller.Step(Blind({0, 0, 0}, &places.away));
    EXPECT_EQ(detour.reason, MoveReason::kDetour);
    EXPECT_DOUBLE_EQ(detour.distance_m, options.detour_m);
    EXPECT_EQ(controller.Step(Blind({0, 0, 0}, &places.away)).reason, MoveReason::kHomeVector);  // the retry
  }
  HomingObservation stalled = Blind({0, 0, 0}, &places.away);
  stalled.stalled = true;
  const HomingAction failed = controller.Step(stalled);
  EXPECT_EQ(failed.kind, HomingActionKind::kFailed);
  EXPECT_EQ(failed.limit, HomingLimit::kStalled);
}

TEST(HomingController, CleanStepResetsTheStallCount) {
  const TwoPlaces places;
  HomingOptions options;
  options.max_stall_retries = 1;
  HomingController controller = places.Controller(options);
  HomingObservation stalled = Blind({0, 0, 0}, &places.away);
  stalled.stalled = true;
  for (int round = 0; round < 3; ++round) {
    EXPECT_EQ(controller.Step(stalled).reason, MoveReason::kBackOff);
    controller.Step(Blind({0, 0, 0}, &places.away));                                             // turn
    controller.Step(Blind({0, 0, 0}, &places.away));                                             // detour
    EXPECT_EQ(controller.Step(Blind({0, 0, 0}, &places.away)).reason, MoveReason::kHomeVector);  // retry
    EXPECT_EQ(controller.Step(Blind({0, 0, 0}, &places.away)).reason, MoveReason::kHomeVector);  // clean step
  }
}

// Where the straight drive from `from` to `to` first meets the wall segment a-b, as a fraction of
// the drive; nullopt when it does not.
std::optional<double> CrossingFraction(cv::Point2d from, cv::Point2d to, cv::Point2d a, cv::Point2d b) {
  const cv::Point2d d = to - from, e = b - a;
  const double denominator = d.x * e.y - d.y * e.x;
  if (std::abs(denominator) < 1e-12) return std::nullopt;
  const double t = ((a.x - from.x) * e.y - (a.y - from.y) * e.x) / denominator;
  const double u = ((a.x - from.x) * d.y - (a.y - from.y) * d.x) / denominator;
  if (t < 0 || t > 1 || u < 0 || u > 1) return std::nullopt;
  return t;
}

TEST(HomingController, GetsAroundAnObstacleThatStallsTheBase) {
  // A 0.6 m box side across the straight path home; the base stalls 5 cm before it.
  const std::vector<Landmark> landmarks = LandmarksOnWalls(4.0, 3.4, 600, 5);
  const drivers::Pose2D home{1.0, 1.0, 0};
  const cv::Point2d wall_a(1.9, 2.1), wall_b(2.3, 1.65);
  int stalls = 0, arrivals = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    HomingOptions options;
    options.seed = seed;
    HomingController controller(MakeHomeAlv(SignatureSeenFrom(landmarks, home), 0, {}), options);
    drivers::Pose2D pose{3.2, 2.9, 0};
    bool stalled = false;
    HomingAction action;
    for (int i = 0; i < 300 && !action.finished(); ++i) {
      const PlaceSignature seen = SignatureSeenFrom(landmarks, pose);
      HomingObservation observation{
          &seen, {AlignmentSource::kHeading, pose.theta_rad}, pose, stalled, std::nullopt};
      action = controller.Step(observation);
      if (action.finished()) break;
      const drivers::Pose2D target = Execute(pose, action);
      stalled = false;
      const std::optional<double> hit =
          CrossingFraction({pose.x_m, pose.y_m}, {target.x_m, target.y_m}, wall_a, wall_b);
      if (hit && action.kind == HomingActionKind::kMove) {
        const double length = std::abs(action.distance_m);
        const double fraction = std::max(0.0, *hit - 0.05 / length);
        pose.theta_rad = target.theta_rad;
        pose.x_m += fraction * (target.x_m - pose.x_m);
        pose.y_m += fraction * (target.y_m - pose.y_m);
        stalled = true;
        ++stalls;
      } else {
        pose = target;
      }
    }
    if (action.kind == HomingActionKind::kArrived &&
        std::hypot(pose.x_m - home.x_m, pose.y_m - home.y_m) < 0.3) {
      ++arrivals;
    }
  }
  EXPECT_GT(stalls, 0);    // the box was in the way
  EXPECT_GE(arrivals, 4);  // and the stall handling got around it (5 seeds)
}

TEST(HomingController, OptionsAreCheckedAndMustMatchTheHome) {
  HomingOptions options;
  options.step_m = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = {};
  options.min_step_m = options.step_m;
  EXPECT_THROW(HomingController(HomeAlv{}, options), std::invalid_argument);
  options = {};
  options.alv.filter = ElevationFilter::kLowerHalf;
  try {
    HomingController controller(HomeAlv{}, options);
    FAIL();
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("filter"), std::string::npos);
  }
}

}  // namespace homing_controller_test
}  // namespace robotd::navigation
