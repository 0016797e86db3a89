#include "daemon/command_registry.h"

#include <gtest/gtest.h>

namespace robotd {
namespace command_registry_test {

using protocol::Json;

class CommandRegistryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    registry_.Register("echo", "returns its args",
                       {{"text", ArgType::kString, true, ""}, {"times", ArgType::kInteger, false, ""},
                        {"tags", ArgType::kStringList, false, ""}},
                       [](const CommandContext& context, const Json& args) {
                         return Json{{"text", args["text"]}, {"client", context.client_id}};
                       });
    registry_.Register("fail", "", {}, [](const CommandContext&, const Json&) -> Json {
      throw protocol::CommandError(protocol::kBusy, "robot is busy");
    });
    registry_.Register("crash", "", {}, [](const CommandContext&, const Json&) -> Json {
      throw std::runtime_error("boom");
    });
  }
  Json Run(const std::string& cmd, Json args) {
    return Json::parse(registry_.Dispatch(CommandContext{9}, protocol::Request{1, cmd, std::move(args)}));
  }
  CommandRegistry registry_;
};

TEST_F(CommandRegistryTest, DispatchesToHandler) {
  Json reply = Run("echo", {{"text", "hi"}});
  EXPECT_TRUE(reply["ok"].get<bool>());
  EXPECT_EQ(reply["result"]["text"], "hi");
  EXPECT_EQ(reply["result"]["client"], 9);
  EXPECT_EQ(reply["id"], 1);
}

TEST_F(CommandRegistryTest, UnknownCommand) {
  Json reply = Run("nope", Json::object());
  EXPECT_EQ(reply["error"]["code"], protocol::kUnknownCommand);
}

TEST_F(CommandRegistryTest, ArgumentErrorsNameTheArgument) {
  Json missing = Run("echo", Json::object());
  EXPECT_EQ(missing["error"]["code"], protocol::kInvalidArgs);
  EXPECT_NE(missing["error"]["message"].get<std::string>().find("\"text\""), std::string::npos);
  Json wrong = Run("echo", {{"text", 3}});
  EXPECT_NE(wrong["error"]["message"].get<std::string>().find("must be a string"), std::string::npos);
  Json not_integer = Run("echo", {{"text", "a"}, {"times", 1.5}});
  EXPECT_NE(not_integer["error"]["message"].get<std::string>().find("must be an integer"), std::string::npos);
  Json bad_list = Run("echo", {{"text", "a"}, {"tags", {"x", 1}}});
  EXPECT_NE(bad_list["error"]["message"].get<std::string>().find("array of strings"), std::string::npos);
  Json unknown = Run("echo", {{"text", "a"}, {"colour", "red"}});
  EXPECT_NE(unknown["error"]["message"].get<std::string>().find("unknown argument \"colour\""), std::string::npos);
}

TEST_F(CommandRegistryTest, HandlerErrorsBecomeErrorReplies) {
  EXPECT_EQ(Run("fail", Json::object())["error"]["code"], protocol::kBusy);
  Json crash = Run("crash", Json::object());
  EXPECT_EQ(crash["error"]["code"], protocol::kInternal);
  EXPECT_NE(crash["error"]["message"].get<std::string>().find("boom"), std::string::npos);
}

TEST_F(CommandRegistryTest, DescribeListsCommands) {
  Json list = registry_.Describe();
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[1]["cmd"], "echo");
  EXPECT_EQ(list[1]["args"].size(), 3u);
  EXPECT_THROW(registry_.Register("echo", "", {}, nullptr), std::logic_error);
}

}  // namespace command_registry_test
}  // namespace robotd
