#include "daemon/line_framer.h"

#include <gtest/gtest.h>

namespace robotd {
namespace line_framer_test {

TEST(LineFramer, SplitsLinesAcrossChunks) {
  LineFramer framer(100);
  EXPECT_TRUE(framer.Feed("{\"a\":").empty());
  auto lines = framer.Feed("1}\n{\"b\":2}\r\n\n{\"c\"");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].text, "{\"a\":1}");
  EXPECT_EQ(lines[1].text, "{\"b\":2}");  // CR stripped, empty line skipped
  EXPECT_EQ(framer.pending(), 4u);
}

TEST(LineFramer, OverLongLineIsReportedOnceAndSkipped) {
  LineFramer framer(10);
  auto lines = framer.Feed(std::string(8, 'x'));
  EXPECT_TRUE(lines.empty());
  lines = framer.Feed(std::string(50, 'y'));
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_TRUE(lines[0].too_long);
  EXPECT_EQ(framer.pending(), 0u);  // memory stays bounded while the line goes on
  lines = framer.Feed(std::string(50, 'y') + "\nok\n");
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_FALSE(lines[0].too_long);
  EXPECT_EQ(lines[0].text, "ok");
}

TEST(LineFramer, LineOfExactlyTheCapPasses) {
  LineFramer framer(5);
  auto lines = framer.Feed("12345\n123456\n");
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].text, "12345");
  EXPECT_TRUE(lines[1].too_long);
}

}  // namespace line_framer_test
}  // namespace robotd
