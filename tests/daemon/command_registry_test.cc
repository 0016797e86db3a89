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

// Who may run what: a read-only connection runs only kRead commands; the allow list keeps help,
// status and the stop commands whatever it says, and an entry that matches nothing is an error.
class CommandAccessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto handler = [](const CommandContext&, const Json&) { return Json{{"ran", true}}; };
    for (const char* name : {"help", "status", "map.list", "map.show"})
      registry_.Register(name, "", {}, handler, CommandAccess::kRead);
    for (const char* name : {"base.stop", "cancel"}) registry_.Register(name, "", {}, handler, CommandAccess::kStop);
    for (const char* name : {"map.add_node", "map.remove", "goto", "shutdown"}) registry_.Register(name, "", {}, handler);
  }
  std::string Code(const std::string& cmd, bool read_only = false) {
    const Json reply = Json::parse(registry_.Dispatch(CommandContext{3, read_only}, protocol::Request{1, cmd, Json::object()}));
    return reply["ok"].get<bool>() ? "ok" : reply["error"]["code"].get<std::string>();
  }
  CommandRegistry registry_;
};

TEST_F(CommandAccessTest, AReadOnlyConnectionRunsOnlyReadCommands) {
  for (const char* cmd : {"help", "status", "map.list"}) EXPECT_EQ(Code(cmd, true), "ok") << cmd;
  for (const char* cmd : {"map.add_node", "goto", "shutdown", "base.stop", "cancel"}) {
    EXPECT_EQ(Code(cmd, true), protocol::kNotAllowed) << cmd;
    EXPECT_EQ(Code(cmd, false), "ok") << cmd;
  }
  const Json reply = Json::parse(registry_.Dispatch(CommandContext{3, true}, protocol::Request{1, "goto", Json::object()}));
  EXPECT_NE(reply["error"]["message"].get<std::string>().find("read-only socket"), std::string::npos);
}

TEST_F(CommandAccessTest, TheAllowListTakesNamesAndPrefixesButNeverTheStopCommands) {
  registry_.SetAllowed({"map.*", "goto"});
  for (const char* cmd : {"map.list", "map.add_node", "map.remove", "goto", "help", "status", "base.stop", "cancel"})
    EXPECT_EQ(Code(cmd), "ok") << cmd;
  EXPECT_EQ(Code("shutdown"), protocol::kNotAllowed);
  registry_.SetAllowed({"map.list"});
  EXPECT_EQ(Code("map.add_node"), protocol::kNotAllowed);
  EXPECT_EQ(Code("goto"), protocol::kNotAllowed);
  EXPECT_EQ(Code("base.stop"), "ok");
  registry_.SetAllowed({});  // nothing but what is always allowed
  EXPECT_EQ(Code("map.list"), protocol::kNotAllowed);
  EXPECT_EQ(Code("status"), "ok");
  registry_.SetAllowed({"*"});
  EXPECT_EQ(Code("shutdown"), "ok");
  // "map.*" must not match a command that merely starts with "map" ("mapper").
  registry_.Register("mapper", "", {}, [](const CommandContext&, const Json&) { return Json::object(); });
  registry_.SetAllowed({"map.*"});
  EXPECT_EQ(Code("mapper"), protocol::kNotAllowed);
  try {
    registry_.SetAllowed({"map.*", "mpa.list"});
    FAIL() << "a typo was accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("\"mpa.list\" matches no command"), std::string::npos);
  }
  const Json described = registry_.Describe();
  for (const Json& command : described) {
    if (command["cmd"] == "shutdown") {
      EXPECT_EQ(command["access"], "control");
      EXPECT_FALSE(command["allowed"].get<bool>());
    }
  }
}

TEST_F(CommandRegistryTest, OversizedArgumentsAreRefusedBeforeTheHandler) {
  Json long_text = Run("echo", {{"text", std::string(kMaxStringArgBytes + 1, 'a')}});
  EXPECT_EQ(long_text["error"]["code"], protocol::kInvalidArgs);
  EXPECT_NE(long_text["error"]["message"].get<std::string>().find("longer than"), std::string::npos);
  EXPECT_TRUE(Run("echo", {{"text", std::string(kMaxStringArgBytes, 'a')}})["ok"].get<bool>());
  Json many = Run("echo", {{"text", "a"}, {"tags", std::vector<std::string>(kMaxListArgItems + 1, "t")}});
  EXPECT_NE(many["error"]["message"].get<std::string>().find("more than"), std::string::npos);
  Json long_item = Run("echo", {{"text", "a"}, {"tags", {std::string(kMaxStringArgBytes + 1, 'b')}}});
  EXPECT_EQ(long_item["error"]["code"], protocol::kInvalidArgs);
}

}  // namespace command_registry_test
}  // namespace robotd
