#include "daemon/server.h"

#include <gtest/gtest.h>
#include <grp.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <thread>

#include "daemon/client.h"
#include "support/temp_dir.h"

namespace robotd {
namespace server_test {

using protocol::Json;
using std::chrono::milliseconds;

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    registry_.Register("ping", "", {{"n", ArgType::kInteger, false, ""}},
                       [](const CommandContext& context, const Json& args) {
                         return Json{{"pong", args.value("n", 0)}, {"client", context.client_id}};
                       });
    registry_.Register("subscribe", "", {{"streams", ArgType::kStringList, true, ""}},
                       [this](const CommandContext& context, const Json& args) {
                         server_->Subscribe(context.client_id, args["streams"].get<std::vector<std::string>>());
                         return Json::object();
                       });
    options_.socket_path = dir_ / "s.sock";
    options_.max_line_bytes = 1024;
    options_.max_clients = 30;
    server_ = std::make_unique<Server>(options_, registry_, hub_);
    server_->Bind();
    server_->Start();
  }
  void TearDown() override { server_->Stop(); }

  test_support::TempDir dir_;
  CommandRegistry registry_;
  EventHub hub_;
  ServerOptions options_;
  std::unique_ptr<Server> server_;
};

TEST_F(ServerTest, AnswersRequests) {
  Client client(options_.socket_path);
  Json reply = client.Call("ping", {{"n", 4}}, milliseconds(2000));
  EXPECT_TRUE(reply["ok"].get<bool>());
  EXPECT_EQ(reply["result"]["pong"], 4);
}

TEST_F(ServerTest, SocketHasMode0660) {
  struct stat st {};
  ASSERT_EQ(::stat(options_.socket_path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0660u);
}

TEST_F(ServerTest, GarbageGetsErrorsAndConnectionSurvives) {
  Client client(options_.socket_path);
  client.SendRaw("this is not json\n[1]\n{\"id\":3,\"cmd\":\"nope\"}\n{\"id\":4,\"cmd\":\"ping\",\"args\":{\"n\":\"x\"}}\n");
  std::vector<std::string> codes;
  for (int i = 0; i < 4; ++i) {
    auto message = client.NextMessage(milliseconds(2000));
    ASSERT_TRUE(message.has_value());
    codes.push_back((*message)["error"]["code"]);
  }
  EXPECT_EQ(codes, (std::vector<std::string>{"parse_error", "invalid_request", "unknown_command", "invalid_args"}));
  EXPECT_TRUE(client.Call("ping", Json::object(), milliseconds(2000))["ok"].get<bool>());
}

TEST_F(ServerTest, OverLongLineIsRejectedWithoutDisconnect) {
  Client client(options_.socket_path);
  client.SendRaw(std::string(5000, 'x') + "\n");
  auto message = client.NextMessage(milliseconds(2000));
  ASSERT_TRUE(message.has_value());
  EXPECT_EQ((*message)["error"]["code"], "line_too_long");
  EXPECT_TRUE(client.Call("ping", Json::object(), milliseconds(2000))["ok"].get<bool>());
}

TEST_F(ServerTest, ClientThatDisconnectsMidLineAffectsNoOne) {
  Client steady(options_.socket_path);
  {
    Client rude(options_.socket_path);
    rude.SendRaw("{\"id\":1,\"cmd\":\"pi");
  }
  EXPECT_TRUE(steady.Call("ping", Json::object(), milliseconds(2000))["ok"].get<bool>());
}

TEST_F(ServerTest, TwentyConcurrentClients) {
  std::vector<std::thread> threads;
  std::atomic<int> good{0};
  for (int t = 0; t < 20; ++t) {
    threads.emplace_back([&, t] {
      Client client(options_.socket_path);
      for (int i = 0; i < 25; ++i) {
        Json reply = client.Call("ping", {{"n", t * 100 + i}}, milliseconds(5000));
        if (reply["ok"].get<bool>() && reply["result"]["pong"] == t * 100 + i) ++good;
      }
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(good.load(), 500);
}

TEST_F(ServerTest, TooManyClientsAreToldBusy) {
  std::vector<std::unique_ptr<Client>> clients;
  for (size_t i = 0; i < options_.max_clients; ++i) {
    clients.push_back(std::make_unique<Client>(options_.socket_path));
    clients.back()->Call("ping", Json::object(), milliseconds(2000));
  }
  Client extra(options_.socket_path);
  auto message = extra.NextMessage(milliseconds(2000));
  ASSERT_TRUE(message.has_value());
  EXPECT_EQ((*message)["error"]["code"], "busy");
}

TEST_F(ServerTest, EventsReachSubscribersAndTargets) {
  Client subscriber(options_.socket_path);
  Client bystander(options_.socket_path);
  subscriber.Call("subscribe", {{"streams", {"stats"}}}, milliseconds(2000));
  const uint64_t bystander_id = bystander.Call("ping", Json::object(), milliseconds(2000))["result"]["client"];
  hub_.Publish("stats", {{"n", 1}});
  hub_.Publish("nav", {{"goal", 7}}, bystander_id);
  auto event = subscriber.NextMessage(milliseconds(2000));
  ASSERT_TRUE(event.has_value());
  EXPECT_EQ((*event)["event"], "stats");
  EXPECT_EQ((*event)["data"]["n"], 1);
  auto targeted = bystander.NextMessage(milliseconds(2000));
  ASSERT_TRUE(targeted.has_value());
  EXPECT_EQ((*targeted)["event"], "nav");
  // Neither sees the other's events.
  EXPECT_FALSE(subscriber.NextMessage(milliseconds(100)).has_value());
  EXPECT_FALSE(bystander.NextMessage(milliseconds(100)).has_value());
}

TEST_F(ServerTest, SecondServerOnSamePathIsRefused) {
  CommandRegistry registry;
  EventHub hub;
  Server second(options_, registry, hub);
  EXPECT_THROW(second.Bind(), ServerError);
}

TEST(ServerBind, StaleSocketIsReplacedAndRegularFileIsNot) {
  test_support::TempDir dir;
  ServerOptions options;
  options.socket_path = dir / "s.sock";
  {
    // A socket file nobody listens on, as a crashed daemon leaves it.
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strcpy(address.sun_path, options.socket_path.c_str());
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
    ::close(fd);
  }
  CommandRegistry registry;
  EventHub hub;
  {
    Server server(options, registry, hub);
    EXPECT_NO_THROW(server.Bind());
  }
  EXPECT_FALSE(std::filesystem::exists(options.socket_path));  // removed on stop
  std::ofstream(options.socket_path) << "precious";
  Server server(options, registry, hub);
  EXPECT_THROW(server.Bind(), ServerError);
  EXPECT_TRUE(std::filesystem::exists(options.socket_path));
}

// Connects to `path` as another user (uid `uid`, primary group `gid`, no supplementary groups)
// in a child process; returns the child's connect() errno, 0 when it connected.
int ConnectErrnoAs(const std::filesystem::path& path, uid_t uid, gid_t gid) {
  const pid_t child = ::fork();
  if (child == 0) {
    if (::setgroups(0, nullptr) != 0 || ::setgid(gid) != 0 || ::setuid(uid) != 0) ::_exit(200);
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, path.c_str(), sizeof(address.sun_path) - 1);
    const int result = ::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address));
    ::_exit(result == 0 ? 0 : (errno & 0x7f));
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The socket's mode is the access control: another user gets EACCES on the 0660 socket unless it
// is in the socket's group, and reaches the 0666 read-only one, where it can only read.
TEST(ServerAccess, AnotherUserIsRefusedTheSocketButNotItsGroupOrTheReadOnlySocket) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to act as a second user";
  test_support::TempDir dir;
  std::filesystem::permissions(dir.path(), std::filesystem::perms(0755));  // only the sockets' modes guard
  CommandRegistry registry;
  registry.Register("status", "", {}, [](const CommandContext&, const Json&) { return Json{{"up", true}}; },
                    CommandAccess::kRead);
  registry.Register("goto", "", {}, [](const CommandContext&, const Json&) { return Json{{"moving", true}}; });
  EventHub hub;
  ServerOptions options;
  options.socket_path = dir / "robotd.sock";
  options.read_only_socket_path = dir / "ro" / "robotd-ro.sock";  // its directory is created 0755
  Server server(options, registry, hub);
  server.Bind();
  server.Start();
  struct stat st {};
  ASSERT_EQ(::stat(options.read_only_socket_path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0666u);
  ASSERT_EQ(::stat(options.read_only_socket_path.parent_path().c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0755u);
  constexpr uid_t kNobody = 65534;
  constexpr gid_t kNogroup = 65534;
  EXPECT_EQ(ConnectErrnoAs(options.socket_path, kNobody, kNogroup), EACCES);
  EXPECT_EQ(ConnectErrnoAs(options.socket_path, kNobody, 0), 0);  // in the socket's group (root's)
  EXPECT_EQ(ConnectErrnoAs(options.read_only_socket_path, kNobody, kNogroup), 0);

  Client read_only(options.read_only_socket_path);
  EXPECT_TRUE(read_only.Call("status", Json::object(), milliseconds(2000))["ok"].get<bool>());
  const Json refused = read_only.Call("goto", Json::object(), milliseconds(2000));
  EXPECT_EQ(refused["error"]["code"], protocol::kNotAllowed);
  Client control(options.socket_path);
  EXPECT_TRUE(control.Call("goto", Json::object(), milliseconds(2000))["ok"].get<bool>());
  server.Stop();
  EXPECT_FALSE(std::filesystem::exists(options.read_only_socket_path));
  EXPECT_FALSE(std::filesystem::exists(options.socket_path));
}

TEST(ServerAccess, TheReadOnlySocketMustDifferFromTheMainOne) {
  CommandRegistry registry;
  EventHub hub;
  ServerOptions options;
  options.socket_path = "/tmp/robotd-test-same.sock";
  options.read_only_socket_path = options.socket_path;
  EXPECT_THROW(Server(options, registry, hub), std::invalid_argument);
}

}  // namespace server_test
}  // namespace robotd
