#include "drivers/ptu46/ptu46_unit_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace robotd::drivers::ptu46 {
namespace ptu46_unit_model_test {

Ptu46UnitOptions Terse() {
  Ptu46UnitOptions options;
  options.echo = false;
  options.verbose = false;
  return options;
}

// Sends each command in turn (at time 0) and expects the unit's reply to it.
void ExpectReplies(Ptu46UnitModel& unit, const std::vector<std::pair<std::string, std::string>>& exchanges) {
  for (const auto& [command, reply] : exchanges)
    EXPECT_EQ(unit.Execute(command, Seconds(0)).reply, reply) << command;
}

TEST(Ptu46UnitModel, QueriesInTerseAndVerboseMode) {
  Ptu46UnitModel unit(Terse());
  ExpectReplies(unit, {{"PR", "* 185.1428"},
                       {"px", "* 3090"},
                       {"TN", "* -907"},
                       {"pu", "* 2902"},
                       {"FV", "*"},
                       {"PP", "* Current Pan position is 0"},
                       {"F", "* ASCII verbose mode"}});
}

TEST(Ptu46UnitModel, OutOfRangeValuesAreRefusedWithTheUnitsWords) {
  Ptu46UnitModel unit(Terse());
  ExpectReplies(unit, {{"POS", "! Illegal argument"}, {"PPx", "! Illegal argument"}});
  // Positions beyond the limits.
  ExpectReplies(unit, {{"PP3500", "! Maximum allowable Pan position is 3090"},
                       {"TP-1000", "! Minimum allowable Tilt position is -907"}});
  // Speeds beyond the unit's PL..PU.
  ExpectReplies(unit, {{"PS3000", "! Pan speed cannot exceed 2902 positions/sec"},
                       {"PS10", "! Motor speed cannot be less than 31 pos/sec"}});
  // With limits disabled the unit accepts them (manual p.10).
  ExpectReplies(unit, {{"LD", "*"}, {"PP3500", "*"}});
}

TEST(Ptu46UnitModel, TrapezoidalMotionTakesTheExpectedTime) {
  Ptu46UnitModel unit(Terse());
  unit.Execute("PS1000", Seconds(0));
  unit.Execute("PA2000", Seconds(0));
  unit.Execute("PP2000", Seconds(0));
  // 2000 positions at 1000 pos/s with 2000 pos/s^2: 0.5 s up, 1.5 s cruise, 0.5 s down = 2.5 s.
  EXPECT_NEAR(unit.Position(Axis::kPan, Seconds(0.5)), 250, 3);  // a t^2 / 2
  EXPECT_NEAR(unit.Position(Axis::kPan, Seconds(1.5)), 1250, 3);
  EXPECT_TRUE(unit.Moving(Seconds(2.4)));
  EXPECT_FALSE(unit.Moving(Seconds(2.55)));
  EXPECT_EQ(unit.Position(Axis::kPan, Seconds(2.6)), 2000);
  EXPECT_EQ(unit.Position(Axis::kTilt, Seconds(2.6)), 0);
}

TEST(Ptu46UnitModel, NewTargetsTakeEffectMidMoveAndOffsetsAreRelative) {
  Ptu46UnitModel unit(Terse());
  unit.Execute("PP2000", Seconds(0));
  unit.Execute("PP-100", Seconds(0.5));
  EXPECT_EQ(unit.Position(Axis::kPan, Seconds(10)), -100);
  unit.Execute("PO300", Seconds(10));
  EXPECT_EQ(unit.Position(Axis::kPan, Seconds(20)), 200);
  EXPECT_EQ(unit.Execute("PO3000", Seconds(20)).reply, "! Maximum allowable Pan position is 3090");
}

TEST(Ptu46UnitModel, SlavedModeWaitsForAwait) {
  Ptu46UnitModel unit(Terse());
  unit.Execute("S", Seconds(0));
  unit.Execute("PP500", Seconds(0));
  EXPECT_EQ(unit.Position(Axis::kPan, Seconds(5)), 0);
  const auto await = unit.Execute("A", Seconds(5));
  EXPECT_EQ(await.completion, Ptu46UnitModel::Completion::kAfterMotion);
  EXPECT_TRUE(unit.Moving(Seconds(5.1)));
  EXPECT_EQ(unit.Position(Axis::kPan, Seconds(10)), 500);
}

TEST(Ptu46UnitModel, HaltDeceleratesToAStop) {
  Ptu46UnitModel unit(Terse());
  unit.Execute("PP3000", Seconds(0));
  unit.Execute("H", Seconds(1.0));  // at 1000 pos/s, 2000 pos/s^2: stops 250 positions later
  const long stopped = unit.Position(Axis::kPan, Seconds(5));
  EXPECT_FALSE(unit.Moving(Seconds(5)));
  EXPECT_GT(stopped, 700);
  EXPECT_LT(stopped, 1100);
}

TEST(Ptu46UnitModel, AJammedAxisStaysPut) {
  Ptu46UnitModel unit(Terse());
  unit.Execute("PP1000", Seconds(0));
  unit.SetJammed(Axis::kPan, true, Seconds(0.2));
  const long at = unit.Position(Axis::kPan, Seconds(0.2));
  EXPECT_EQ(unit.Position(Axis::kPan, Seconds(5)), at);
  EXPECT_TRUE(unit.Moving(Seconds(5)));
  unit.SetJammed(Axis::kPan, false, Seconds(5));
  EXPECT_EQ(unit.Position(Axis::kPan, Seconds(10)), 1000);
}

TEST(Ptu46UnitModel, UncalibratedUnitNeedsAReset) {
  Ptu46UnitOptions options = Terse();
  options.calibrated = false;
  Ptu46UnitModel unit(options);
  EXPECT_EQ(unit.Execute("PX", Seconds(0)).reply, "* 0");
  EXPECT_EQ(unit.Execute("PP10", Seconds(0)).reply, "! Axis Error");
  EXPECT_EQ(unit.Execute("R", Seconds(0)).completion, Ptu46UnitModel::Completion::kAfterReset);
  unit.FinishReset(Seconds(1));
  EXPECT_EQ(unit.Execute("PX", Seconds(1)).reply, "* 3090");
  EXPECT_EQ(unit.Execute("PP10", Seconds(1)).reply, "*");
}

TEST(Ptu46UnitModel, EchoAndModesFollowTheirCommands) {
  Ptu46UnitOptions options;
  Ptu46UnitModel unit(options);
  EXPECT_TRUE(unit.echo());
  unit.Execute("ed", Seconds(0));
  EXPECT_FALSE(unit.echo());
  EXPECT_EQ(unit.Execute("E", Seconds(0)).reply, "* Echoing OFF");
  EXPECT_EQ(unit.Execute("ft", Seconds(0)).reply, "*");
  EXPECT_EQ(unit.Execute("pp", Seconds(0)).reply, "* 0");
  EXPECT_EQ(unit.Execute("v", Seconds(0)).reply, "* " + options.firmware);
}

}  // namespace ptu46_unit_model_test
}  // namespace robotd::drivers::ptu46
