#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "daemon/camera_feed.h"
#include "daemon/panorama_task.h"
#include "daemon/scheduler.h"
#include "daemon/server.h"
#include "drivers/pattern/pattern_camera.h"
#include "support/error_of.h"

namespace robotd {
namespace daemon_options_check_test {

using test_support::ErrorOf;

TEST(DaemonOptionsCheckTest, TheLoopsCheckTheirOptionsWhenBuilt) {
  drivers::PatternCamera camera(drivers::PatternCameraOptions{}, MakeSteadyClock());
  FrameMailbox frames("scheduler");
  SchedulerOptions scheduler;
  scheduler.frame_budget_ms = -1;
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] {
              Scheduler{scheduler, camera, frames, MakeSteadyClock(), {}, {}, {}};
            }),
            "SchedulerOptions.frame_budget_ms: must be in [0, 10000], got -1");
  CommandRegistry commands;
  EventHub events;
  ServerOptions server;
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] {
              Server{server, commands, events};
            }),
            "ServerOptions.socket_path: must not be empty");
  server.socket_path = "/tmp/robotd-options-check.sock";
  server.max_backlog_bytes = server.max_event_backlog_bytes - 1;
  EXPECT_THAT(ErrorOf<std::invalid_argument>([&] {
                Server{server, commands, events};
              }),
              ::testing::HasSubstr("ServerOptions.max_backlog_bytes"));
  CameraFeedOptions feed;
  feed.grab_timeout_s = 0;
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] {
              CameraFeed{feed, camera, nullptr, nullptr, nullptr};
            }),
            "CameraFeedOptions.grab_timeout_s: must be in (0, 2], got 0");
  PanoramaTaskOptions panorama;
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] { panorama.Check(); }),
            "PanoramaTaskOptions.output_dir: must not be empty");
}

}  // namespace daemon_options_check_test
}  // namespace robotd
