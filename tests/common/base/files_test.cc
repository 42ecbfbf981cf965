#include "common/base/files.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "gtest/gtest.h"

namespace fedec::base {
namespace {

class FilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/fedec_files_test.XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::system(("rm -rf " + dir_).c_str()); }
  std::string dir_;
};

TEST_F(FilesTest, AtomicWriteThenReadRoundTrips) {
  std::string path = JoinPath(dir_, "model.bin");
  std::string data(100000, '\0');
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<char>(i * 7);
  ASSERT_TRUE(WriteFileAtomically(path, data).ok());
  StatusOr<std::string> back = ReadFile(path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(*back, data);
}

TEST_F(FilesTest, AtomicWriteReplacesAndLeavesNoTemporaryFiles) {
  std::string path = JoinPath(dir_, "state.json");
  ASSERT_TRUE(WriteFileAtomically(path, "old").ok());
  ASSERT_TRUE(WriteFileAtomically(path, "new contents").ok());
  EXPECT_EQ(*ReadFile(path), "new contents");
  std::string listing = dir_ + "/listing";
  std::system(("ls -A " + dir_ + " > " + listing).c_str());
  EXPECT_EQ(*ReadFile(listing), "listing\nstate.json\n");
}

TEST_F(FilesTest, AtomicWriteSetsTheMode) {
  std::string path = JoinPath(dir_, "robot.key");
  ASSERT_TRUE(WriteFileAtomically(path, "secret", 0600).ok());
  struct stat st;
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
}

TEST_F(FilesTest, AtomicWriteIntoMissingDirectoryNamesThePath) {
  std::string path = JoinPath(dir_, "missing/x.bin");
  Status s = WriteFileAtomically(path, "x");
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find(dir_ + "/missing/x.bin.tmp"), std::string::npos) << s;
}

TEST_F(FilesTest, ReadMissingFileIsNotFoundAndNamesThePath) {
  StatusOr<std::string> r = ReadFile(dir_ + "/nope");
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
  EXPECT_NE(r.status().message().find(dir_ + "/nope"), std::string::npos);
}

TEST_F(FilesTest, ReadCappedRefusesLargerFilesBeforeReading) {
  std::string path = JoinPath(dir_, "big");
  ASSERT_TRUE(WriteFileAtomically(path, std::string(2000, 'x')).ok());
  StatusOr<std::string> r = ReadFileCapped(path, 1000);
  EXPECT_EQ(r.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(r.status().message().find("2000 bytes exceeds the cap of 1000"),
            std::string::npos)
      << r.status();
  EXPECT_TRUE(ReadFileCapped(path, 2000).ok());
}

TEST_F(FilesTest, ReadingADirectoryIsAnError) {
  EXPECT_EQ(ReadFile(dir_).status().code(), StatusCode::kInvalidArgument);
}

TEST_F(FilesTest, MakeDirectoriesCreatesParentsAndIsIdempotent) {
  std::string deep = dir_ + "/a/b/c";
  ASSERT_TRUE(MakeDirectories(deep).ok());
  EXPECT_TRUE(PathExists(deep));
  EXPECT_TRUE(MakeDirectories(deep).ok());
  ASSERT_TRUE(WriteFileAtomically(dir_ + "/file", "x").ok());
  EXPECT_EQ(MakeDirectories(dir_ + "/file").code(), StatusCode::kFailedPrecondition);
}

TEST_F(FilesTest, FsyncDirectoryOfMissingDirectoryFails) {
  EXPECT_TRUE(FsyncDirectory(dir_).ok());
  EXPECT_EQ(FsyncDirectory(dir_ + "/none").code(), StatusCode::kNotFound);
}

TEST(Paths, DirNameAndJoin) {
  EXPECT_EQ(DirName("/var/lib/fedec/x.bin"), "/var/lib/fedec");
  EXPECT_EQ(DirName("x.bin"), ".");
  EXPECT_EQ(DirName("/x"), "/");
  EXPECT_EQ(JoinPath("/a", "b"), "/a/b");
  EXPECT_EQ(JoinPath("/a/", "b"), "/a/b");
  EXPECT_EQ(JoinPath("", "b"), "b");
}

}  // namespace
}  // namespace fedec::base
