#include "robot/robot_config.h"

#include <regex>
#include <string>

#include "common/base/files.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::robot {
namespace {

using ::testing::HasSubstr;

TEST(RobotConfig, ExampleConfigLoadsAndDocumentsEveryKey) {
  const std::string path = std::string(FEDEC_SOURCE_DIR) + "/deploy/config/fedec-robot.toml";
  RobotConfig config;
  base::ConfigSchema schema("fedec-robot", "test");
  RegisterRobotConfig(schema, &config);
  ASSERT_TRUE(schema.LoadTomlFile(path).ok()) << schema.LoadTomlFile(path);
  std::string text = *base::ReadFile(path);
  for (const auto& key : schema.keys()) {
    std::regex line("(^|\n)#? ?" + key.key + " = ");
    EXPECT_TRUE(std::regex_search(text, line)) << path << " does not document " << key.key;
  }
}

TEST(RobotConfig, RejectsIdsThatCannotBeFileNames) {
  RobotConfig config;
  base::ConfigSchema schema("fedec-robot", "test");
  RegisterRobotConfig(schema, &config);
  EXPECT_TRUE(schema.LoadToml("id = \"forest-1\"", "t").ok());
  EXPECT_EQ(config.id, "forest-1");
  EXPECT_THAT(std::string(schema.LoadToml("id = \"../etc\"", "t").message()),
              HasSubstr("character '/' is not allowed"));
  EXPECT_FALSE(schema.LoadToml("id = \"\"", "t").ok());
}

TEST(RobotConfig, EmbedderIsImagestatsOrOnnxPath) {
  RobotConfig config;
  base::ConfigSchema schema("fedec-robot", "test");
  RegisterRobotConfig(schema, &config);
  EXPECT_TRUE(schema.LoadToml("embedder = \"onnx:/opt/resnet18.onnx\"", "t").ok());
  EXPECT_FALSE(schema.LoadToml("embedder = \"onnx:\"", "t").ok());
  EXPECT_FALSE(schema.LoadToml("embedder = \"resnet\"", "t").ok());
}

TEST(RobotConfig, UploadRateMustBePositive) {
  RobotConfig config;
  base::ConfigSchema schema("fedec-robot", "test");
  RegisterRobotConfig(schema, &config);
  EXPECT_THAT(std::string(schema.LoadToml("upload_mbps = 0", "t").message()),
              HasSubstr("key 'upload_mbps' = 0 is out of range"));
}

}  // namespace
}  // namespace fedec::robot
