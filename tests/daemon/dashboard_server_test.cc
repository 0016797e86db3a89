#include "daemon/dashboard_server.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <opencv2/core.hpp>
#include <thread>

#include "support/temp_dir.h"
#include "support/wait_until.h"

namespace robotd {
namespace dashboard_server_test {

using namespace std::chrono_literals;
using protocol::Json;
using test_support::WaitUntil;

// The real command server and dashboard on loopback; the commands are the test's own (the
// dashboard only forwards to whatever the registry holds, as robotctl's socket does).
class DashboardServerTest : public ::testing::Test {
 protected:
  DashboardServerTest() : map_(dir_ / "map.rbtmap") {
    commands_.Register("status", "", {}, [](const CommandContext&, const Json&) {
      return Json{{"answer", 42}};
    });
    commands_.Register("map.list", "", {}, [](const CommandContext&, const Json&) {
      return Json{{"nodes", Json::array({{{"name", "kitchen"}}})}, {"edges", Json::array()}};
    });
    commands_.Register(
        "goto", "", {{"node", ArgType::kString, true, ""}},
        [this](const CommandContext& context, const Json& args) {
          gotos_.fetch_add(1);
          goto_client_.store(context.client_id);
          events_.Publish("nav",
                          {{"goal_id", 7}, {"kind", "goto"}, {"state", "accepted"}, {"node", args["node"]}},
                          context.client_id);
          return Json{{"goal_id", 7}, {"state", "accepted"}};
        });
    commands_.Register("cancel", "", {{"goal_id", ArgType::kInteger, true, ""}},
                       [this](const CommandContext&, const Json& args) {
                         if (args["goal_id"] != 7)
                           throw protocol::CommandError(protocol::kNotFound, "no such goal");
                         return Json{{"cancel_requested", true}};
                       });
  }
  ~DashboardServerTest() override {
    if (dashboard_) dashboard_->Stop();
    server_->Stop();
  }

  void Start(DashboardOptions options) {
    options.enabled = true;
    options.port = 0;
    ServerOptions server_options;
    server_options.socket_path = dir_ / "robotd.sock";
    server_ = std::make_unique<Server>(server_options, commands_, events_);
    dashboard_ =
        std::make_unique<DashboardServer>(options, *server_, map_, frames_, Json{{"panels", Json::array()}});
    server_->SetEventObserver([this](const Event& event) { dashboard_->OnEvent(event); });
    server_->Bind();
    dashboard_->Bind();
    server_->Start();
    dashboard_->Start();
    client_ = std::make_unique<httplib::Client>("127.0.0.1", dashboard_->port());
    client_->set_read_timeout(5, 0);
  }
  static DashboardOptions WithToken(std::string token) {
    DashboardOptions options;
    options.token = std::move(token);
    return options;
  }

  httplib::Result PostGoto(const std::string& authorization) {
    httplib::Headers headers;
    if (!authorization.empty()) headers.emplace("Authorization", authorization);
    return client_->Post("/api/goto", headers, R"({"node": "kitchen"})", "application/json");
  }

  // Reads /api/events on its own connection into `received` until `stop` is set.
  std::thread ReadEvents(std::string& received, std::mutex& mutex, std::atomic<bool>& stop) {
    return std::thread([this, &received, &mutex, &stop] {
      httplib::Client client("127.0.0.1", dashboard_->port());
      client.set_read_timeout(5, 0);
      client.Get("/api/events", [&](const char* data, size_t length) {
        std::lock_guard lock(mutex);
        received.append(data, length);
        return !stop.load();
      });
    });
  }

  void PutFrame(uint64_t sequence) {
    auto frame = std::make_shared<drivers::Frame>();
    frame->image = cv::Mat(120, 160, CV_8UC3, cv::Scalar(40, 90, static_cast<double>(sequence % 255)));
    frame->sequence = sequence;
    frame->timestamp = Seconds(static_cast<double>(sequence) / 30.0);
    frames_->Put(frame);
  }

  test_support::TempDir dir_;
  CommandRegistry commands_;
  EventHub events_;
  MapStore map_;
  std::shared_ptr<FrameMailbox> frames_ = std::make_shared<FrameMailbox>("dashboard");
  std::unique_ptr<Server> server_;
  std::unique_ptr<DashboardServer> dashboard_;
  std::unique_ptr<httplib::Client> client_;
  std::atomic<int> gotos_{0};
  std::atomic<uint64_t> goto_client_{0};
};

TEST_F(DashboardServerTest, GotoWithoutTheRightTokenIsRefusedAndReachesNoHandler) {
  Start(WithToken("s3cret"));
  auto missing = PostGoto("");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 401);
  auto wrong = PostGoto("Bearer s3creT");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 401);
  EXPECT_EQ(Json::parse(wrong->body)["error"]["code"], "not_allowed");
  auto cancel = client_->Post("/api/cancel", R"({"goal_id": 7})", "application/json");
  ASSERT_TRUE(cancel);
  EXPECT_EQ(cancel->status, 401);
  EXPECT_EQ(gotos_.load(), 0);

  auto accepted = PostGoto("Bearer s3cret");
  ASSERT_TRUE(accepted);
  EXPECT_EQ(accepted->status, 200);
  const Json reply = Json::parse(accepted->body);
  EXPECT_TRUE(reply["ok"]);
  EXPECT_EQ(reply["result"]["goal_id"], 7);
  EXPECT_EQ(gotos_.load(), 1);
  EXPECT_EQ(goto_client_.load(), kDashboardClientId);
}

TEST_F(DashboardServerTest, CommandErrorsKeepTheirCodeAndGetAnHttpStatus) {
  Start(WithToken("t"));
  httplib::Headers auth{{"Authorization", "Bearer t"}};
  auto unknown = client_->Post("/api/cancel", auth, R"({"goal_id": 3})", "application/json");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 404);
  EXPECT_EQ(Json::parse(unknown->body)["error"]["code"], "not_found");
  auto bad_args = client_->Post("/api/goto", auth, R"({"place": "kitchen"})", "application/json");
  ASSERT_TRUE(bad_args);
  EXPECT_EQ(bad_args->status, 400);
  EXPECT_EQ(Json::parse(bad_args->body)["error"]["code"], "invalid_args");
  auto not_json = client_->Post("/api/goto", auth, "kitchen", "text/plain");
  ASSERT_TRUE(not_json);
  EXPECT_EQ(not_json->status, 400);
  EXPECT_EQ(gotos_.load(), 0);
}

TEST_F(DashboardServerTest, WithoutAConfiguredTokenMovingIsOffButViewsWork) {
  Start(DashboardOptions{});
  auto refused = PostGoto("Bearer ");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 403);
  EXPECT_EQ(gotos_.load(), 0);
  auto status = client_->Get("/api/status");
  ASSERT_TRUE(status);
  EXPECT_EQ(status->status, 200);
  EXPECT_FALSE(Json::parse(status->body)["result"]["dashboard"]["moving_commands"]);
}

TEST_F(DashboardServerTest, SnapshotsAreTheCommandsRepliesAsJson) {
  Start(WithToken("t"));
  auto status = client_->Get("/api/status");
  ASSERT_TRUE(status);
  EXPECT_EQ(status->status, 200);
  EXPECT_EQ(status->get_header_value("Content-Type"), "application/json");
  const Json json = Json::parse(status->body);
  EXPECT_EQ(json["result"]["answer"], 42);
  EXPECT_GT(json["result"]["process"]["resident_mb"].get<double>(), 1.0);
  EXPECT_GT(json["result"]["process"]["cpu_s"].get<double>(), 0.0);
  EXPECT_EQ(json["result"]["dashboard"]["event_streams"], 0);
  auto map = client_->Get("/api/map");
  ASSERT_TRUE(map);
  EXPECT_EQ(Json::parse(map->body)["result"]["nodes"][0]["name"], "kitchen");
  auto world = client_->Get("/api/world");
  ASSERT_TRUE(world);
  EXPECT_TRUE(Json::parse(world->body)["result"]["panels"].is_array());
  auto thumbnail = client_->Get("/api/thumbnail?node=nowhere");
  ASSERT_TRUE(thumbnail);
  EXPECT_EQ(thumbnail->status, 404);
}

TEST_F(DashboardServerTest, ServesThePageItsScriptAndStyle) {
  Start(DashboardOptions{});
  auto page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<title>robotd dashboard</title>"), std::string::npos);
  auto script = client_->Get("/dashboard.js");
  ASSERT_TRUE(script);
  EXPECT_EQ(script->status, 200);
  EXPECT_NE(script->get_header_value("Content-Type").find("javascript"), std::string::npos);
  EXPECT_NE(script->body.find("EventSource"), std::string::npos);
  auto style = client_->Get("/dashboard.css");
  ASSERT_TRUE(style);
  EXPECT_EQ(style->status, 200);
  auto missing = client_->Get("/nothing.js");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
}

TEST_F(DashboardServerTest, RefusesRequestsAddressedToAnotherHost) {
  Start(DashboardOptions{});
  auto rebound = client_->Get("/api/status", {{"Host", "attacker.example:8080"}});
  ASSERT_TRUE(rebound);
  EXPECT_EQ(rebound->status, 403);
  // A name that only starts like a loopback address is another host.
  auto lookalike = client_->Get("/api/status", {{"Host", "127.attacker.example:8080"}});
  ASSERT_TRUE(lookalike);
  EXPECT_EQ(lookalike->status, 403);
  for (const char* host : {"localhost:8080", "127.0.0.1:8080", "127.1.2.3", "[::1]:8080"}) {
    auto loopback = client_->Get("/api/status", {{"Host", host}});
    ASSERT_TRUE(loopback);
    EXPECT_EQ(loopback->status, 200) << host;
  }
}

TEST_F(DashboardServerTest, EventStreamDeliversThePublicStreamsAndGoalFeedback) {
  Start(WithToken("t"));
  std::string received;
  std::mutex mutex;
  std::atomic<bool> stop{false};
  std::thread reader = ReadEvents(received, mutex, stop);
  auto contains = [&](const std::string& text) {
    std::lock_guard lock(mutex);
    return received.find(text) != std::string::npos;
  };
  ASSERT_TRUE(WaitUntil([&] { return contains("event: hello"); }, 5));
  ASSERT_TRUE(WaitUntil([&] { return dashboard_->Status()["event_streams"] == 1; }, 5));
  events_.Publish("stats", {{"frames", 12}});
  events_.Publish("detections", {{"frame_sequence", 5}});
  events_.Publish("recognize", {{"request_id", 1}}, 3);  // a client's own answer: not for the page
  ASSERT_EQ(PostGoto("Bearer t")->status, 200);          // its feedback is addressed to no socket client
  EXPECT_TRUE(WaitUntil([&] { return contains("\"state\":\"accepted\""); }, 5));
  EXPECT_TRUE(contains("event: stats\ndata: {\"frames\":12}\n\n"));
  EXPECT_TRUE(contains("event: detections\ndata: {\"frame_sequence\":5}\n\n"));
  EXPECT_TRUE(contains("event: nav\ndata: "));
  EXPECT_FALSE(contains("request_id"));
  stop.store(true);
  events_.Publish("stats", {{"frames", 13}});  // lets the reader see `stop`
  reader.join();
}

TEST_F(DashboardServerTest, APageThatDoesNotReadNeitherBlocksTheServerNorOtherPages) {
  DashboardOptions options = WithToken("t");
  options.events.queue_messages = 16;
  Start(options);
  // A client that asks for the event stream and never reads it, with a tiny receive buffer.
  const int stuck = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(stuck, 0);
  const int small = 4096;
  ::setsockopt(stuck, SOL_SOCKET, SO_RCVBUF, &small, sizeof(small));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(dashboard_->port()));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(stuck, reinterpret_cast<const sockaddr*>(&address), sizeof(address)), 0);
  const std::string request = "GET /api/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ASSERT_EQ(::send(stuck, request.data(), request.size(), 0), static_cast<ssize_t>(request.size()));
  ASSERT_TRUE(WaitUntil([&] { return dashboard_->Status()["event_streams"] == 1; }, 5));

  std::string received;
  std::mutex mutex;
  std::atomic<bool> stop{false};
  std::thread reader = ReadEvents(received, mutex, stop);
  ASSERT_TRUE(WaitUntil([&] { return dashboard_->Status()["event_streams"] == 2; }, 5));

  // 4 MB of events, far more than the stuck client's socket and queue hold.
  const std::string padding(20000, 'x');
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 200; ++i) events_.Publish("detections", {{"index", i}, {"padding", padding}});
  events_.Publish("nav", {{"last", true}});
  auto seen_last = [&] {
    std::lock_guard lock(mutex);
    return received.find("\"last\":true") != std::string::npos;
  };
  EXPECT_TRUE(WaitUntil(seen_last, 15));
  // Bounded by the work, not by the stuck page (0.3 s in release; generous for TSan on a loaded machine).
  EXPECT_LT(std::chrono::steady_clock::now() - start, 8s);
  // The command server still answers at once, and the stuck page only missed events.
  const auto before = std::chrono::steady_clock::now();
  auto status = client_->Get("/api/status");
  ASSERT_TRUE(status);
  EXPECT_EQ(status->status, 200);
  EXPECT_LT(std::chrono::steady_clock::now() - before, 1s);
  EXPECT_GT(dashboard_->Status()["events_dropped"].get<uint64_t>(), 0u);
  stop.store(true);
  events_.Publish("stats", {});
  reader.join();
  ::close(stuck);
}

TEST_F(DashboardServerTest, FramesAreEncodedOnlyWhileAPageAsksAndAtMostAtTheirRate) {
  DashboardOptions options;
  options.frames.max_rate_hz = 5;
  options.frames.idle_after_s = 0.5;
  Start(options);
  std::atomic<bool> feeding{true};
  std::thread camera([&] {
    for (uint64_t sequence = 1; feeding.load(); ++sequence) {
      PutFrame(sequence);
      std::this_thread::sleep_for(10ms);  // 100 Hz
    }
  });
  std::this_thread::sleep_for(600ms);
  EXPECT_EQ(dashboard_->Status()["frames_encoded"], 0);  // nobody watches: nothing is encoded

  // A page polls until it has shown 6 frames (bounded by 20 s for a loaded sanitizer build).
  uint64_t have = 0;
  int got = 0;
  const auto start = std::chrono::steady_clock::now();
  while (got < 6 && std::chrono::steady_clock::now() - start < 20s) {
    auto frame = client_->Get("/api/frame?have=" + std::to_string(have));
    ASSERT_TRUE(frame);
    if (frame->status == 204) continue;
    ASSERT_EQ(frame->status, 200);
    EXPECT_EQ(frame->get_header_value("Content-Type"), "image/jpeg");
    EXPECT_EQ(frame->body.substr(0, 2), "\xFF\xD8");
    EXPECT_EQ(frame->get_header_value("X-Frame-Width"), "160");
    const uint64_t sequence = std::stoull(frame->get_header_value("X-Frame-Sequence"));
    EXPECT_NE(sequence, have);  // each poll gets a newer frame
    have = sequence;
    ++got;
  }
  const double watched_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const uint64_t encoded = dashboard_->Status()["frames_encoded"].get<uint64_t>();
  EXPECT_EQ(got, 6);
  // At most 5 Hz while watched (the camera gave 100 Hz): one more for the first frame, one for slack.
  EXPECT_LE(static_cast<double>(encoded), 5 * watched_s + 2) << "watched for " << watched_s << " s";
  std::this_thread::sleep_for(1s);  // the page went away: encoding stops
  const uint64_t idle = dashboard_->Status()["frames_encoded"].get<uint64_t>();
  std::this_thread::sleep_for(600ms);
  EXPECT_EQ(dashboard_->Status()["frames_encoded"].get<uint64_t>(), idle);
  feeding.store(false);
  camera.join();
}

TEST_F(DashboardServerTest, StopsAtOnceWithAnOpenEventStreamAndAWaitingFramePoll) {
  Start(DashboardOptions{});
  std::string received;
  std::mutex mutex;
  std::atomic<bool> stop{false};
  std::thread reader = ReadEvents(received, mutex, stop);
  std::thread poller([&] {
    httplib::Client client("127.0.0.1", dashboard_->port());
    client.Get("/api/frame");  // no frame ever comes
  });
  ASSERT_TRUE(WaitUntil([&] { return dashboard_->Status()["event_streams"] == 1; }, 5));
  std::this_thread::sleep_for(100ms);
  const auto start = std::chrono::steady_clock::now();
  dashboard_->Stop();
  EXPECT_LT(std::chrono::steady_clock::now() - start, 1s);
  reader.join();
  poller.join();
}

TEST(DashboardOptions, CheckNamesTheField) {
  DashboardOptions options;
  options.enabled = true;
  options.host = "192.168.1.5";
  try {
    options.Check();
    FAIL();
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("DashboardOptions.host"), std::string::npos);
  }
  options.allow_remote = true;
  EXPECT_NO_THROW(options.Check());
  options.threads = 3;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options.threads = 8;
  options.frames.max_rate_hz = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

}  // namespace dashboard_server_test
}  // namespace robotd
