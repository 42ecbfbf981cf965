#include "common/base/config.h"

#include <unistd.h>

#include <string>
#include <vector>

#include "common/base/files.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::base {
namespace {

using ::testing::HasSubstr;

struct Settings {
  int min_pts = 2;
  int64_t burst_bytes = 65536;
  double deadline_s = 600;
  std::string eps = "auto";
  std::string codec = "int8";
  bool join = false;
};

class ConfigTest : public ::testing::Test {
 protected:
  ConfigTest() : schema_("prog", "A test program.") {
    schema_.Int("min_pts", &s_.min_pts, 1, 1000, "DBSCAN minPts")
        .Int("throttle.burst_bytes", &s_.burst_bytes, 1, 1 << 20, "bucket size")
        .Double("round_deadline_s", &s_.deadline_s, 1, 86400, "round deadline")
        .String("eps", &s_.eps, "radius",
                [](std::string_view v) {
                  return v == "auto" || v == "0.5" ? OkStatus()
                                                   : InvalidArgumentError("not a radius");
                })
        .Choice("codec", &s_.codec, {"fp32", "int8"}, "codec")
        .Bool("join", &s_.join, "join only");
  }

  StatusOr<CommandLine> Parse(std::vector<std::string> args) {
    args.insert(args.begin(), "prog");
    std::vector<const char*> argv;
    for (const auto& a : args) argv.push_back(a.c_str());
    return schema_.Parse(static_cast<int>(argv.size()), argv.data());
  }

  std::string WriteTemp(const std::string& text) {
    char tmpl[] = "/tmp/fedec_config_test.XXXXXX";
    int fd = ::mkstemp(tmpl);
    ::close(fd);
    std::string path = tmpl;
    EXPECT_TRUE(WriteFileAtomically(path, text).ok());
    temp_files_.push_back(path);
    return path;
  }
  ~ConfigTest() override {
    for (const auto& f : temp_files_) ::unlink(f.c_str());
  }

  Settings s_;
  ConfigSchema schema_;
  std::vector<std::string> temp_files_;
};

TEST_F(ConfigTest, DefaultsStandWithoutFileOrFlags) {
  ASSERT_TRUE(Parse({}).ok());
  EXPECT_EQ(s_.min_pts, 2);
  EXPECT_EQ(s_.codec, "int8");
  EXPECT_FALSE(s_.join);
}

TEST_F(ConfigTest, TomlSetsKeysIncludingTables) {
  ASSERT_TRUE(schema_
                  .LoadToml("min_pts = 3\nround_deadline_s = 30\ncodec = \"fp32\"\n"
                            "join = true\n[throttle]\nburst_bytes = 4096\n",
                            "test.toml")
                  .ok());
  EXPECT_EQ(s_.min_pts, 3);
  EXPECT_DOUBLE_EQ(s_.deadline_s, 30.0) << "integers are accepted for numbers";
  EXPECT_EQ(s_.codec, "fp32");
  EXPECT_TRUE(s_.join);
  EXPECT_EQ(s_.burst_bytes, 4096);
}

TEST_F(ConfigTest, FlagsOverrideTheFile) {
  std::string path = WriteTemp("min_pts = 3\ncodec = \"fp32\"\n");
  StatusOr<CommandLine> cl = Parse({"--config", path, "--min-pts", "5", "--join"});
  ASSERT_TRUE(cl.ok()) << cl.status();
  EXPECT_EQ(cl->config_file, path);
  EXPECT_EQ(s_.min_pts, 5);
  EXPECT_EQ(s_.codec, "fp32");
  EXPECT_TRUE(s_.join);
}

TEST_F(ConfigTest, BoolFlagTakesAnExplicitValue) {
  std::string path = WriteTemp("join = true\n");
  ASSERT_TRUE(Parse({"--config", path, "--join=false"}).ok());
  EXPECT_FALSE(s_.join);
}

TEST_F(ConfigTest, DottedKeysGetDashedFlags) {
  ASSERT_TRUE(Parse({"--throttle-burst-bytes", "1024"}).ok());
  EXPECT_EQ(s_.burst_bytes, 1024);
}

struct BadInput {
  const char* name;
  std::vector<std::string> args;  // Flags; "@" + text means a config file with that text.
  std::vector<const char*> message_parts;
  friend void PrintTo(const BadInput& b, std::ostream* os) { *os << b.name; }
};

class ConfigRejects : public ConfigTest, public ::testing::WithParamInterface<BadInput> {};

TEST_P(ConfigRejects, WithAnErrorNamingSourceKeyAndValue) {
  std::vector<std::string> args;
  std::string file;
  for (const auto& a : GetParam().args) {
    if (a.starts_with("@")) {
      file = WriteTemp(a.substr(1));
      args.push_back("--config");
      args.push_back(file);
    } else {
      args.push_back(a);
    }
  }
  StatusOr<CommandLine> cl = Parse(args);
  ASSERT_FALSE(cl.ok());
  std::string message(cl.status().message());
  for (const char* part : GetParam().message_parts) {
    std::string expected = part;
    if (size_t at = expected.find("FILE"); at != std::string::npos) {
      expected.replace(at, 4, file);
    }
    EXPECT_THAT(message, HasSubstr(expected));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Table, ConfigRejects,
    ::testing::Values(
        BadInput{"IntOutOfRangeInFile", {"@min_pts = 0\n"},
                 {"config FILE", "key 'min_pts' = 0 is out of range [1, 1000]"}},
        BadInput{"IntOutOfRangeOnFlag", {"--min-pts", "5000"},
                 {"flag --min-pts", "'min_pts' = 5000", "[1, 1000]"}},
        BadInput{"NotAnIntegerOnFlag", {"--min-pts", "two"},
                 {"flag --min-pts", "'two' is not an integer", "min_pts"}},
        BadInput{"FloatForIntInFile", {"@min_pts = 2.5\n"},
                 {"config FILE", "key 'min_pts' = 2.5 is not an integer"}},
        BadInput{"StringForNumberInFile", {"@round_deadline_s = \"soon\"\n"},
                 {"key 'round_deadline_s' = \"soon\" is not a number"}},
        BadInput{"DoubleOutOfRange", {"--round-deadline-s", "0.5"},
                 {"flag --round-deadline-s", "'round_deadline_s' = 0.5"}},
        BadInput{"NanDouble", {"--round-deadline-s", "nan"}, {"'nan' is not a number"}},
        BadInput{"UnknownKeyInFile", {"@min_pst = 2\n"},
                 {"config FILE", "unknown key 'min_pst'", "line 1"}},
        BadInput{"UnknownKeyInTable", {"@[throttle]\nburst = 2\n"},
                 {"unknown key 'throttle.burst'"}},
        BadInput{"TomlSyntaxError", {"@min_pts = = 3\n"}, {"config FILE", "line 1"}},
        BadInput{"ChoiceNotInList", {"--codec", "fp8"},
                 {"flag --codec", "'codec' = \"fp8\" is not one of fp32|int8"}},
        BadInput{"ValidatorRejects", {"@eps = \"wide\"\n"},
                 {"key 'eps' = \"wide\": not a radius"}},
        BadInput{"BoolNotABool", {"@join = \"yes\"\n"}, {"key 'join' = \"yes\" is not a boolean"}},
        BadInput{"MissingConfigFile", {"--config", "/nonexistent/fedec.toml"},
                 {"loading config", "/nonexistent/fedec.toml"}},
        BadInput{"UnknownFlag", {"--min-ptz", "2"}, {"--min-ptz"}}),
    [](const ::testing::TestParamInfo<BadInput>& info) { return info.param.name; });

TEST_F(ConfigTest, HelpListsEveryFlagWithDefaultAndRange) {
  std::string help = schema_.HelpText();
  EXPECT_THAT(help, HasSubstr("--min-pts"));
  EXPECT_THAT(help, HasSubstr("DBSCAN minPts [key min_pts; default 2; range [1, 1000]]"));
  EXPECT_THAT(help, HasSubstr("--throttle-burst-bytes"));
  EXPECT_THAT(help, HasSubstr("one of fp32|int8"));
  EXPECT_THAT(help, HasSubstr("--config"));
}

TEST_F(ConfigTest, HelpFlagRequestsExit) {
  testing::internal::CaptureStdout();
  StatusOr<CommandLine> cl = Parse({"--help"});
  std::string out = testing::internal::GetCapturedStdout();
  ASSERT_TRUE(cl.ok());
  EXPECT_TRUE(cl->exit);
  EXPECT_EQ(cl->exit_code, 0);
  EXPECT_THAT(out, HasSubstr("A test program."));
}

TEST_F(ConfigTest, PrintedConfigLoadsBackToTheSameValues) {
  ASSERT_TRUE(Parse({"--min-pts", "7", "--codec", "fp32", "--join", "--eps", "0.5",
                     "--throttle-burst-bytes", "999", "--round-deadline-s", "12.5"})
                  .ok());
  std::string toml = schema_.ToToml();
  EXPECT_THAT(toml, HasSubstr("# DBSCAN minPts (range [1, 1000]). Flag: --min-pts.\n"
                              "min_pts = 7\n"));
  EXPECT_THAT(toml, HasSubstr("[throttle]"));
  Settings fresh;
  ConfigSchema other("prog", "again");
  other.Int("min_pts", &fresh.min_pts, 1, 1000, "")
      .Int("throttle.burst_bytes", &fresh.burst_bytes, 1, 1 << 20, "")
      .Double("round_deadline_s", &fresh.deadline_s, 1, 86400, "")
      .String("eps", &fresh.eps, "")
      .Choice("codec", &fresh.codec, {"fp32", "int8"}, "")
      .Bool("join", &fresh.join, "");
  ASSERT_TRUE(other.LoadToml(toml, "printed").ok()) << toml;
  EXPECT_EQ(fresh.min_pts, 7);
  EXPECT_EQ(fresh.burst_bytes, 999);
  EXPECT_DOUBLE_EQ(fresh.deadline_s, 12.5);
  EXPECT_EQ(fresh.eps, "0.5");
  EXPECT_EQ(fresh.codec, "fp32");
  EXPECT_TRUE(fresh.join);
}

TEST(ConfigSchemaWithoutFile, HasNoConfigFlagButTakesPositionals) {
  std::string out;
  ConfigSchema schema("tool", "no file", /*with_config_file=*/false);
  schema.String("json", &out, "output").AllowPositionals("files", "inputs");
  const char* argv[] = {"tool", "a.bin", "--json", "x.json", "b.bin"};
  StatusOr<CommandLine> cl = schema.Parse(5, argv);
  ASSERT_TRUE(cl.ok()) << cl.status();
  EXPECT_EQ(out, "x.json");
  EXPECT_EQ(cl->positionals, (std::vector<std::string>{"a.bin", "b.bin"}));
  const char* with_config[] = {"tool", "--config", "x.toml"};
  EXPECT_FALSE(schema.Parse(3, with_config).ok());
}

}  // namespace
}  // namespace fedec::base
