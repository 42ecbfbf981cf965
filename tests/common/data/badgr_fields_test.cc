#include "common/data/badgr_fields.h"

#include "gtest/gtest.h"

namespace fedec::data {
namespace {

TEST(BadgrFields, ActionsRoundTripExactly) {
  std::vector<std::array<float, 2>> actions = {
      {1.0f, 0.0f}, {0.7512345f, -0.3125f}, {1.25f, 1.2e-5f}};
  std::string text = FormatActions(actions);
  EXPECT_EQ(text, "1:0;0.7512345:-0.3125;1.25:1.2e-05");
  auto parsed = ParseActions(text);
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(*parsed, actions);
}

TEST(BadgrFields, FlagsRoundTrip) {
  std::vector<uint8_t> flags = {0, 0, 1, 1};
  EXPECT_EQ(FormatFlags(flags), "0011");
  auto parsed = ParseFlags("0011", 4);
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(*parsed, flags);
}

struct BadField {
  const char* name;
  const char* actions;
  const char* flags;
};

class BadgrFieldsRejects : public ::testing::TestWithParam<BadField> {};

TEST_P(BadgrFieldsRejects, WithMessageNamingTheText) {
  const BadField& c = GetParam();
  auto actions = ParseActions(c.actions);
  if (!actions.ok()) {
    EXPECT_FALSE(actions.status().message().empty());
    return;
  }
  auto flags = ParseFlags(c.flags, actions->size());
  ASSERT_FALSE(flags.ok()) << c.name;
  EXPECT_NE(flags.status().message().find(c.flags), std::string::npos) << flags.status();
}

INSTANTIATE_TEST_SUITE_P(
    Table, BadgrFieldsRejects,
    ::testing::Values(BadField{"empty", "", "0"}, BadField{"no_colon", "1;0", "00"},
                      BadField{"not_number", "1:x", "0"}, BadField{"nan", "nan:0", "0"},
                      BadField{"inf", "1:inf", "0"}, BadField{"space", "1: 0", "0"},
                      BadField{"flag_length", "1:0;1:0", "0"},
                      BadField{"flag_char", "1:0;1:0", "02"},
                      BadField{"flag_goes_back", "1:0;1:0", "10"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(BadgrFields, RejectsTooManySteps) {
  std::string text;
  for (int t = 0; t < 65; ++t) {
    if (t > 0) text += ';';
    text += "1:0";
  }
  EXPECT_FALSE(ParseActions(text).ok());
}

}  // namespace
}  // namespace fedec::data
