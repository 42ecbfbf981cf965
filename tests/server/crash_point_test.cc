#include "server/crash_point.h"

#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace fedec::server {
namespace {

TEST(CrashPoint, EmptySpecInstallsNoHook) {
  StatusOr<CrashPointSpec> spec = ParseCrashPoint("");
  ASSERT_TRUE(spec.ok());
  EXPECT_TRUE(spec->point.empty());
  EXPECT_EQ(CrashPointHook(*spec), nullptr);
}

TEST(CrashPoint, ParsesPointAndHitCount) {
  StatusOr<CrashPointSpec> spec = ParseCrashPoint("chunk_synced:3");
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->point, "chunk_synced");
  EXPECT_EQ(spec->hit, 3);
  spec = ParseCrashPoint("generation_blobs_done");
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->hit, 1);
}

struct BadSpec {
  const char* spec;
  const char* message;
};

TEST(CrashPoint, RefusesBadSpecsNamingTheValue) {
  for (const BadSpec& bad : std::vector<BadSpec>{
           {"chunk_writen:1", "unknown point 'chunk_writen' (known: chunk_written, "},
           {"chunk_written:0", "'0' is not a hit count >= 1"},
           {"chunk_written:x", "'x' is not a hit count >= 1"},
           {"chunk_written:2x", "'2x' is not a hit count"},
           {":3", "unknown point ''"}}) {
    StatusOr<CrashPointSpec> spec = ParseCrashPoint(bad.spec);
    ASSERT_FALSE(spec.ok()) << bad.spec;
    EXPECT_EQ(spec.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(spec.status().message().find(bad.message), std::string::npos) << spec.status();
    EXPECT_NE(spec.status().message().find(std::string("'") + bad.spec + "'"), std::string::npos)
        << spec.status();
  }
}

TEST(CrashPoint, HookDiesOnTheNthHitOfItsPointOnly) {
  int deaths = 0;
  auto hook = CrashPointHook({"upload_renamed", 2}, [&] { ++deaths; });
  ASSERT_NE(hook, nullptr);
  hook("chunk_written");
  hook("upload_renamed");
  EXPECT_EQ(deaths, 0);
  hook("chunk_synced");
  hook("upload_renamed");
  EXPECT_EQ(deaths, 1);
  hook("upload_renamed");
  EXPECT_EQ(deaths, 1) << "only the N-th hit";
}

TEST(CrashPointDeathTest, DefaultHookIsSigkill) {
  auto hook = CrashPointHook({"chunk_written", 1});
  EXPECT_EXIT(hook("chunk_written"), ::testing::KilledBySignal(SIGKILL), "");
}

}  // namespace
}  // namespace fedec::server
