#include "drivers/ptu46/ptu46_protocol.h"

#include <gtest/gtest.h>

namespace robotd::drivers::ptu46 {
namespace ptu46_protocol_test {

std::vector<UnitEvent> FeedAll(ReplyParser& parser, std::string_view bytes) { return parser.Feed(bytes); }

TEST(Ptu46Protocol, TerseAndVerboseRepliesWithEveryLineEnd) {
  for (const char* end : {"\r", "\n", "\r\n"}) {
    ReplyParser parser;
    const auto events = FeedAll(parser, std::string("*") + end + "* -907" + end + "* Current Pan position is 1234" + end +
                                             "! Maximum allowable Pan position is 3090" + end);
    ASSERT_EQ(events.size(), 4u) << "line end " << int(end[0]);
    EXPECT_EQ(std::get<Reply>(events[0]), (Reply{true, ""}));
    EXPECT_EQ(std::get<Reply>(events[1]), (Reply{true, "-907"}));
    EXPECT_EQ(std::get<Reply>(events[2]), (Reply{true, "Current Pan position is 1234"}));
    EXPECT_EQ(std::get<Reply>(events[3]), (Reply{false, "Maximum allowable Pan position is 3090"}));
  }
}

TEST(Ptu46Protocol, RepliesSplitAcrossReadsAndEmptyLinesIgnored) {
  ReplyParser parser;
  EXPECT_TRUE(parser.Feed("\r\n\r\n* 1").empty());
  EXPECT_TRUE(parser.HasPartialLine());
  const auto events = parser.Feed("85.1428\r\n");
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(std::get<Reply>(events[0]).text, "185.1428");
}

TEST(Ptu46Protocol, UnsolicitedLimitTokensBetweenAndInsideReplies) {
  ReplyParser parser;
  const auto events = parser.Feed("!P* 12\r\n* 3!T4\r\n");
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(std::get<LimitHit>(events[0]).axis, Axis::kPan);
  EXPECT_EQ(std::get<Reply>(events[1]).text, "12");
  EXPECT_EQ(std::get<LimitHit>(events[2]).axis, Axis::kTilt);
  EXPECT_EQ(std::get<Reply>(events[3]).text, "34");
}

TEST(Ptu46Protocol, ResetReplyWithAndWithoutLineEnd) {
  ReplyParser parser;
  auto events = parser.Feed("!T!T!P!P*\r\n");
  ASSERT_EQ(events.size(), 5u);
  EXPECT_TRUE(std::holds_alternative<LimitHit>(events[3]));
  EXPECT_EQ(std::get<Reply>(events[4]), (Reply{true, ""}));
  // A bare "*" without a line end completes only when the caller says the line went quiet.
  events = parser.Feed("!T!T!P!P*");
  EXPECT_EQ(events.size(), 4u);
  const auto ack = parser.CompleteBareAck();
  ASSERT_TRUE(ack.has_value());
  EXPECT_TRUE(ack->ok);
  EXPECT_FALSE(parser.HasPartialLine());
  parser.Feed("* 12");
  EXPECT_FALSE(parser.CompleteBareAck().has_value());  // a value might still be arriving
}

TEST(Ptu46Protocol, EchoedCommandsAndNoiseLines) {
  EXPECT_EQ(ParseReplyLine("pp * 22"), (Reply{true, "22"}));
  EXPECT_EQ(ParseReplyLine("PP5000 ! Maximum allowable Pan position is 3090"),
            (Reply{false, "Maximum allowable Pan position is 3090"}));
  EXPECT_EQ(ParseReplyLine("ed *"), (Reply{true, ""}));
  EXPECT_FALSE(ParseReplyLine("pp").has_value());
  EXPECT_FALSE(ParseReplyLine("\x01#@\xfe junk").has_value());
  EXPECT_FALSE(ParseReplyLine("Initializing...*").has_value());  // E-series banner, not a reply
  EXPECT_FALSE(ParseReplyLine("   ").has_value());
  ReplyParser parser;
  const auto events = parser.Feed("\x13\x7f garbage \x80\r\n* 5\r\n");
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(std::get<Reply>(events[0]).text, "5");
}

// Found by fuzz/ptu_reply_fuzzer: a babbling port grew the pending line without bound, and a
// reply number beyond a long was converted anyway (undefined).
TEST(Ptu46Protocol, NoiseWithoutLineEndsIsBoundedAndHugeNumbersRefused) {
  ReplyParser parser;
  const std::string noise(100000, 'x');
  EXPECT_TRUE(parser.Feed(noise).empty());
  EXPECT_LE(parser.PartialLineBytes(), kMaxLineBytes);
  const auto events = parser.Feed(noise + "!P\r* 5\r");
  ASSERT_EQ(events.size(), 2u);  // the limit token inside the noise still counts
  EXPECT_EQ(std::get<LimitHit>(events[0]).axis, Axis::kPan);
  EXPECT_EQ(std::get<Reply>(events[1]).text, "5");
  EXPECT_FALSE(FirstInteger("* 99999999999999999999999").has_value());
  EXPECT_EQ(FirstInteger("-9000000000000000000"), -9000000000000000000L);
}

TEST(Ptu46Protocol, NumbersInTerseAndVerboseText) {
  EXPECT_EQ(FirstInteger("1234"), 1234);
  EXPECT_EQ(FirstInteger("-907"), -907);
  EXPECT_EQ(FirstInteger("Minimum Pan position is -3090"), -3090);
  EXPECT_EQ(FirstNumber("185.1428 seconds arc per position"), 185.1428);
  EXPECT_EQ(FirstNumber("46.2857"), 46.2857);
  EXPECT_FALSE(FirstInteger("185.1428").has_value());
  EXPECT_FALSE(FirstNumber("Limits enabled").has_value());
  EXPECT_FALSE(FirstNumber("").has_value());
}

TEST(Ptu46Protocol, CommandsEndWithASpace) {
  EXPECT_EQ(FormatCommand("ft"), "ft ");
  EXPECT_EQ(FormatCommand("pp", -1234), "pp-1234 ");
  EXPECT_EQ(FormatCommand("ts", 500), "ts500 ");
}

}  // namespace ptu46_protocol_test
}  // namespace robotd::drivers::ptu46
