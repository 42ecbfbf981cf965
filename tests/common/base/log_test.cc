#include "common/base/log.h"

#include <memory>
#include <mutex>
#include <string>

#include "gtest/gtest.h"
#include "spdlog/sinks/ostream_sink.h"

namespace fedec::base {
namespace {

class LogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out_);
    auto logger = std::make_shared<spdlog::logger>("test", sink);
    logger->set_pattern("%l %v");
    logger->set_level(spdlog::level::info);
    previous_ = spdlog::default_logger();
    spdlog::set_default_logger(logger);
  }
  void TearDown() override { spdlog::set_default_logger(previous_); }
  std::ostringstream out_;
  std::shared_ptr<spdlog::logger> previous_;
};

TEST_F(LogTest, ContextFieldsPrefixEveryLine) {
  Logger log = Logger().With("robot", "r3").With("round", 5);
  log.Info("uploaded {} bytes", 52118);
  EXPECT_EQ(out_.str(), "info [robot=r3 round=5] uploaded 52118 bytes\n");
}

TEST_F(LogTest, WithReturnsACopyAndLeavesTheParentAlone) {
  Logger parent = Logger().With("robot", "r1");
  Logger child = parent.With("round", 2);
  parent.Warning("parent");
  child.Error("child");
  EXPECT_EQ(out_.str(), "warning [robot=r1] parent\nerror [robot=r1 round=2] child\n");
}

TEST_F(LogTest, LinesBelowTheLevelAreDropped) {
  Logger().Debug("hidden {}", 1);
  Logger().Info("shown");
  EXPECT_EQ(out_.str(), "info shown\n");
  SetLogLevel(LogLevel::kError);
  Logger().Warning("hidden too");
  EXPECT_EQ(out_.str(), "info shown\n");
}

TEST(LogLevel, ParsesKnownNamesAndRejectsOthers) {
  EXPECT_EQ(*ParseLogLevel("debug"), LogLevel::kDebug);
  EXPECT_EQ(*ParseLogLevel("warn"), LogLevel::kWarning);
  EXPECT_EQ(*ParseLogLevel("error"), LogLevel::kError);
  StatusOr<LogLevel> bad = ParseLogLevel("loud");
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("'loud'"), std::string::npos);
}

}  // namespace
}  // namespace fedec::base
