#include "server/server_config.h"

#include <regex>
#include <string>

#include "common/base/files.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::server {
namespace {

using ::testing::HasSubstr;

TEST(ServerConfig, ExampleConfigLoadsAndDocumentsEveryKey) {
  const std::string path = std::string(FEDEC_SOURCE_DIR) + "/deploy/config/fedec-server.toml";
  ServerConfig config;
  base::ConfigSchema schema("fedec-server", "test");
  RegisterServerConfig(schema, &config);
  ASSERT_TRUE(schema.LoadTomlFile(path).ok()) << schema.LoadTomlFile(path);
  std::string text = *base::ReadFile(path);
  for (const auto& key : schema.keys()) {
    std::regex line("(^|\n)#? ?" + key.key + " = ");
    EXPECT_TRUE(std::regex_search(text, line)) << path << " does not document " << key.key;
  }
  EXPECT_TRUE(ValidateServerConfig(config).ok());
}

TEST(ServerConfig, EpsAcceptsAutoOrAPositiveNumber) {
  ServerConfig config;
  base::ConfigSchema schema("fedec-server", "test");
  RegisterServerConfig(schema, &config);
  EXPECT_TRUE(schema.LoadToml("eps = \"0.35\"", "t").ok());
  EXPECT_EQ(config.eps, "0.35");
  EXPECT_TRUE(schema.LoadToml("eps = \"auto\"", "t").ok());
  EXPECT_TRUE(schema.LoadToml("eps = \"gap\"", "t").ok());
  EXPECT_EQ(config.eps, "gap");
  EXPECT_TRUE(schema.LoadToml("eps = \"silhouette\"", "t").ok());
  EXPECT_EQ(config.eps, "silhouette");
  Status negative = schema.LoadToml("eps = \"-1\"", "t");
  EXPECT_THAT(std::string(negative.message()), HasSubstr("key 'eps' = \"-1\""));
  EXPECT_FALSE(schema.LoadToml("eps = \"wide\"", "t").ok());
}

TEST(ServerConfig, AggregationIsOneOfThreeRulesWithATrimFractionBelowHalf) {
  ServerConfig config;
  base::ConfigSchema schema("fedec-server", "test");
  RegisterServerConfig(schema, &config);
  EXPECT_EQ(config.aggregation, "mean");
  EXPECT_TRUE(schema.LoadToml("aggregation = \"median\"", "t").ok());
  EXPECT_EQ(config.aggregation, "median");
  EXPECT_TRUE(schema.LoadToml("aggregation = \"trimmed_mean\"\ntrim_fraction = 0.2", "t").ok());
  // Exact on every CPU: toml++ parses "0.2" to the nearest double, as the compiler does.
  EXPECT_EQ(config.trim_fraction, 0.2);
  EXPECT_FALSE(schema.LoadToml("aggregation = \"krum\"", "t").ok());
  EXPECT_FALSE(schema.LoadToml("trim_fraction = 0.5", "t").ok());
}

TEST(ServerConfig, ClusteringIsFedEcByDefaultOrFedAvg) {
  ServerConfig config;
  base::ConfigSchema schema("fedec-server", "test");
  RegisterServerConfig(schema, &config);
  EXPECT_EQ(config.clustering, "fed_ec");
  EXPECT_TRUE(schema.LoadToml("clustering = \"fedavg\"", "t").ok());
  EXPECT_EQ(config.clustering, "fedavg");
  EXPECT_FALSE(schema.LoadToml("clustering = \"kmeans\"", "t").ok());
}

TEST(ServerConfig, ListenMustBeHostPort) {
  ServerConfig config;
  base::ConfigSchema schema("fedec-server", "test");
  RegisterServerConfig(schema, &config);
  Status s = schema.LoadToml("listen = \"7070\"", "server.toml");
  EXPECT_THAT(std::string(s.message()),
              HasSubstr("config server.toml: key 'listen' = \"7070\""));
}

TEST(ServerConfig, QuorumCannotExceedTheFleet) {
  ServerConfig config;
  config.expected_robots = 3;
  config.min_robots = 4;
  EXPECT_THAT(std::string(ValidateServerConfig(config).message()),
              HasSubstr("min_robots = 4 exceeds expected_robots = 3"));
}

}  // namespace
}  // namespace fedec::server
