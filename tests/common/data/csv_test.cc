#include "common/data/csv.h"

#include "gtest/gtest.h"

namespace fedec::data {
namespace {

TEST(Csv, SplitsPlainFields) {
  auto fields = ParseCsvLine("a,b,,c");
  ASSERT_TRUE(fields.ok());
  EXPECT_EQ(*fields, (std::vector<std::string>{"a", "b", "", "c"}));
}

TEST(Csv, QuotedFieldsRoundTrip) {
  std::vector<std::string> fields = {"plain", "with,comma", "with \"quote\"", ""};
  std::string line = FormatCsvLine(fields);
  EXPECT_EQ(line, "plain,\"with,comma\",\"with \"\"quote\"\"\",");
  auto parsed = ParseCsvLine(line);
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(*parsed, fields);
}

TEST(Csv, RejectsUnterminatedQuote) {
  auto fields = ParseCsvLine("a,\"b");
  ASSERT_FALSE(fields.ok());
  EXPECT_NE(fields.status().message().find("unterminated"), std::string::npos);
}

TEST(Csv, RejectsTextAfterClosingQuote) { EXPECT_FALSE(ParseCsvLine("\"a\"b,c").ok()); }

TEST(Csv, SplitLinesAcceptsCrLfAndNoFinalNewline) {
  auto lines = SplitLines("h1,h2\r\nx,y\nz,w");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "h1,h2");
  EXPECT_EQ(lines[2], "z,w");
}

}  // namespace
}  // namespace fedec::data
