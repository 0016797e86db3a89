#include "daemon/dashboard_token.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>

#include "core/atomic_file.h"
#include "support/temp_dir.h"

namespace robotd {
namespace dashboard_token_test {

TEST(DashboardToken, MatchesOnlyTheSameBytes) {
  EXPECT_TRUE(TokenMatches("secret", "secret"));
  EXPECT_FALSE(TokenMatches("secret", "secreT"));
  EXPECT_FALSE(TokenMatches("secret", "secre"));
  EXPECT_FALSE(TokenMatches("secret", "secrets"));
  EXPECT_FALSE(TokenMatches("secret", ""));
  // A repeated prefix must not pass for the token (the comparison wraps around `expected`).
  EXPECT_FALSE(TokenMatches("ab", "abab"));
  EXPECT_FALSE(TokenMatches("", ""));
}

TEST(DashboardToken, CreatesAPrivateRandomTokenFileOnceAndReadsItBack) {
  test_support::TempDir dir;
  const auto path = dir / "sub" / "dashboard.token";
  const std::string token = LoadOrCreateToken(path);
  EXPECT_EQ(token.size(), 64u);
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(LoadOrCreateToken(path), token);
  test_support::TempDir other;
  EXPECT_NE(LoadOrCreateToken(other / "dashboard.token"), token);
}

TEST(DashboardToken, ReadsAGivenFileTrimmedAndRefusesAnEmptyOne) {
  test_support::TempDir dir;
  std::ofstream(dir / "given") << "  my-token \n";
  EXPECT_EQ(LoadOrCreateToken(dir / "given"), "my-token");
  std::ofstream(dir / "empty") << "\n";
  EXPECT_THROW(LoadOrCreateToken(dir / "empty"), FileError);
}

}  // namespace dashboard_token_test
}  // namespace robotd
