#include "daemon/protocol.h"

#include <gtest/gtest.h>

namespace robotd::protocol {
namespace protocol_test {

RequestError ErrorOf(std::string_view line) {
  auto parsed = ParseRequest(line);
  EXPECT_TRUE(std::holds_alternative<RequestError>(parsed)) << line;
  return std::holds_alternative<RequestError>(parsed) ? std::get<RequestError>(parsed) : RequestError{};
}

TEST(Protocol, ParsesRequest) {
  auto parsed = ParseRequest(R"({"id":7,"cmd":"goto","args":{"node":"lab"}})");
  ASSERT_TRUE(std::holds_alternative<Request>(parsed));
  const Request& request = std::get<Request>(parsed);
  EXPECT_EQ(request.id, 7);
  EXPECT_EQ(request.cmd, "goto");
  EXPECT_EQ(request.args["node"], "lab");
}

TEST(Protocol, ArgsAndIdAreOptional) {
  auto parsed = ParseRequest(R"({"cmd":"status"})");
  ASSERT_TRUE(std::holds_alternative<Request>(parsed));
  EXPECT_TRUE(std::get<Request>(parsed).id.is_null());
  EXPECT_TRUE(std::get<Request>(parsed).args.is_object());
}

TEST(Protocol, RejectsMalformedRequests) {
  EXPECT_EQ(ErrorOf("not json").code, kParseError);
  EXPECT_EQ(ErrorOf("{\"cmd\":").code, kParseError);
  EXPECT_EQ(ErrorOf("[1,2]").code, kInvalidRequest);
  EXPECT_EQ(ErrorOf(R"({"id":1})").code, kInvalidRequest);
  EXPECT_EQ(ErrorOf(R"({"id":1,"cmd":5})").code, kInvalidRequest);
  EXPECT_EQ(ErrorOf(R"({"id":1,"cmd":"x","args":[1]})").code, kInvalidRequest);
  EXPECT_EQ(ErrorOf(R"({"id":{"a":1},"cmd":"x"})").code, kInvalidRequest);
  EXPECT_EQ(ErrorOf(R"({"id":1,"cmd":"x","extra":1})").code, kInvalidRequest);
  // The id survives so the client can match the error to its request.
  EXPECT_EQ(ErrorOf(R"({"id":"abc","cmd":5})").id, "abc");
}

TEST(Protocol, RepliesAreSingleJsonLines) {
  const std::string ok = OkReply(3, {{"x", 1}});
  EXPECT_EQ(ok.back(), '\n');
  EXPECT_EQ(ok.find('\n'), ok.size() - 1);
  EXPECT_EQ(Json::parse(ok)["result"]["x"], 1);
  const Json error = Json::parse(ErrorReply("a", kNotFound, "no\nsuch \xff goal"));
  EXPECT_FALSE(error["ok"].get<bool>());
  EXPECT_EQ(error["error"]["code"], kNotFound);
  const Json event = Json::parse(EventMessage("stats", {{"n", 2}}));
  EXPECT_EQ(event["event"], "stats");
  EXPECT_EQ(event["data"]["n"], 2);
}

}  // namespace protocol_test
}  // namespace robotd::protocol
