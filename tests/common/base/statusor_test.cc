#include "common/base/statusor.h"

#include <memory>
#include <string>

#include "gtest/gtest.h"

namespace fedec {
namespace {

StatusOr<int> Half(int x) {
  if (x % 2 != 0) return InvalidArgumentError("odd: " + std::to_string(x));
  return x / 2;
}

StatusOr<int> Quarter(int x) {
  ASSIGN_OR_RETURN(int half, Half(x));
  ASSIGN_OR_RETURN(int quarter, Half(half));
  return quarter;
}

TEST(StatusOr, HoldsAValue) {
  StatusOr<int> v = Half(8);
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(*v, 4);
  EXPECT_TRUE(v.status().ok());
}

TEST(StatusOr, HoldsAnError) {
  StatusOr<int> v = Half(3);
  EXPECT_FALSE(v.ok());
  EXPECT_EQ(v.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(v.value_or(-1), -1);
}

TEST(StatusOr, AssignOrReturnPropagatesTheFirstError) {
  EXPECT_EQ(*Quarter(8), 2);
  EXPECT_EQ(Quarter(6).status().message(), "odd: 3");
  EXPECT_EQ(Quarter(5).status().message(), "odd: 5");
}

TEST(StatusOr, HoldsMoveOnlyValues) {
  StatusOr<std::unique_ptr<int>> v = std::make_unique<int>(7);
  ASSERT_TRUE(v.ok());
  std::unique_ptr<int> p = std::move(v).value();
  EXPECT_EQ(*p, 7);
}

TEST(StatusOr, ConvertsFromACompatibleValue) {
  StatusOr<std::string> s = "text";
  EXPECT_EQ(*s, "text");
  EXPECT_EQ(s->size(), 4u);
}

TEST(StatusOrDeathTest, ValueOfAnErrorIsABug) {
  StatusOr<int> v = NotFoundError("gone");
  EXPECT_DEATH((void)v.value(), "value\\(\\) of an error StatusOr: NOT_FOUND: gone");
}

TEST(StatusOrDeathTest, ConstructingFromOkIsABug) {
  EXPECT_DEATH(StatusOr<int>{OkStatus()}, "from an OK status");
}

}  // namespace
}  // namespace fedec
