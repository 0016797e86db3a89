#include "drivers/reconnecting_device.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/error_of.h"
#include "support/stepping_clock.h"

namespace robotd::drivers {
namespace reconnecting_device_test {

using test_support::ErrorOf;
using test_support::SteppingClock;
using ::testing::HasSubstr;

// A device that is there or not, and counts what the policy asked of it.
class ReconnectingDeviceTest : public ::testing::Test {
 protected:
  ReconnectingDevice& Device() { return device_; }

  std::shared_ptr<SteppingClock> clock_ = std::make_shared<SteppingClock>();
  bool present_ = true;
  int connects_ = 0, disconnects_ = 0;
  ReconnectingDevice device_{"test",
                             Seconds(1.0),
                             clock_,
                             {[this] {
                                ++connects_;
                                if (!present_) throw DriverError("test", "no device");
                              },
                              [this] { ++disconnects_; }}};
};

TEST_F(ReconnectingDeviceTest, AFirstConnectionIsNotAReconnect) {
  EXPECT_TRUE(Device().TryConnect());
  const DeviceHealth health = Device().Health();
  EXPECT_TRUE(health.connected);
  EXPECT_EQ(health.reconnects, 0u);
  EXPECT_EQ(health.errors, 0u);
  EXPECT_TRUE(Device().ever_connected());
}

TEST_F(ReconnectingDeviceTest, ConnectRethrowsAndTryConnectRecords) {
  present_ = false;
  EXPECT_THAT(ErrorOf<DriverError>([&] { Device().Connect(); }), HasSubstr("no device"));
  EXPECT_FALSE(Device().TryConnect());
  const DeviceHealth health = Device().Health();
  EXPECT_FALSE(health.connected);
  EXPECT_THAT(health.last_error, HasSubstr("no device"));
  EXPECT_EQ(health.errors, 1u);  // one outage, however many attempts
  EXPECT_EQ(disconnects_, 2);    // each failed attempt releases what it acquired
}

TEST_F(ReconnectingDeviceTest, ALostLinkIsRetriedAtTheIntervalAndCountedOnce) {
  ASSERT_TRUE(Device().TryConnect());
  Device().Lost("cable out");
  EXPECT_FALSE(Device().connected());
  EXPECT_EQ(disconnects_, 1);
  EXPECT_FALSE(Device().AttemptDue());
  present_ = false;
  // Within the interval nothing is attempted; at 1 s and 2 s it is.
  EXPECT_FALSE(Device().ReconnectBefore(clock_->Now() + Seconds(0.5)));
  EXPECT_EQ(connects_, 1);
  EXPECT_FALSE(Device().ReconnectBefore(clock_->Now() + Seconds(2.0)));
  EXPECT_EQ(connects_, 3);
  EXPECT_EQ(Device().Health().errors, 1u);
  present_ = true;
  EXPECT_TRUE(Device().ReconnectBefore(clock_->Now() + Seconds(2.0)));
  const DeviceHealth health = Device().Health();
  EXPECT_TRUE(health.connected);
  EXPECT_EQ(health.reconnects, 1u);
  EXPECT_TRUE(health.last_error.empty());
}

// A command refused during an outage says what ended the link even after reconnect attempts
// failed for another reason (the goal fault test saw "no such device" hide "hung up").
TEST_F(ReconnectingDeviceTest, TheOutageReasonKeepsWhatEndedTheLinkBesideTheLatestAttempt) {
  ASSERT_TRUE(Device().TryConnect());
  EXPECT_EQ(Device().OutageReason(), "");
  Device().Lost("the device hung up");
  EXPECT_EQ(Device().OutageReason(), "the device hung up");
  present_ = false;
  EXPECT_FALSE(Device().ReconnectBefore(clock_->Now() + Seconds(1.5)));
  EXPECT_THAT(Device().last_error(), HasSubstr("no device"));
  EXPECT_THAT(Device().OutageReason(), ::testing::StartsWith("the device hung up; since then: "));
  EXPECT_THAT(Device().OutageReason(), HasSubstr("no device"));
  // Connected again, the outage is over; a later outage that starts with a failed attempt has
  // that attempt as its cause.
  present_ = true;
  ASSERT_TRUE(Device().ReconnectBefore(clock_->Now() + Seconds(1.5)));
  EXPECT_EQ(Device().OutageReason(), "");
  Device().Disconnect();
  present_ = false;
  EXPECT_FALSE(Device().TryConnect());
  EXPECT_THAT(Device().OutageReason(), HasSubstr("no device"));
  EXPECT_THAT(Device().OutageReason(), ::testing::Not(HasSubstr("since then")));
  EXPECT_THAT(Device().OutageReason(), ::testing::Not(HasSubstr("hung up")));
  // Closed during an outage and opened again: the old loss is not this session's cause.
  present_ = true;
  ASSERT_TRUE(Device().TryConnect());
  Device().Lost("the device hung up");
  Device().Disconnect();
  present_ = false;
  EXPECT_FALSE(Device().TryConnect());
  EXPECT_THAT(Device().OutageReason(), ::testing::Not(HasSubstr("hung up")));
  EXPECT_THAT(Device().OutageReason(), HasSubstr("no device"));
}

TEST_F(ReconnectingDeviceTest, ErrorsThatKeepTheLinkAreCountedAndCanBeCleared) {
  ASSERT_TRUE(Device().TryConnect());
  Device().RecordError("garbled reply");
  EXPECT_TRUE(Device().connected());
  EXPECT_EQ(Device().Health().errors, 1u);
  EXPECT_EQ(Device().last_error(), "garbled reply");
  Device().ClearError();
  EXPECT_TRUE(Device().last_error().empty());
  Device().Disconnect();
  EXPECT_FALSE(Device().connected());
  EXPECT_EQ(Device().Health().errors, 1u);
}

}  // namespace reconnecting_device_test
}  // namespace robotd::drivers
