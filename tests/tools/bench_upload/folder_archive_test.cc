// TarGzFolder: a gzip stream of a ustar archive that tar would read back.
#include "tools/bench_upload/folder_archive.h"

#include <stdlib.h>
#include <zlib.h>

#include <filesystem>

#include "common/base/files.h"
#include "gtest/gtest.h"

namespace fedec::bench_upload {
namespace {

std::string Gunzip(const std::string& gz) {
  z_stream z{};
  CHECK_EQ(inflateInit2(&z, 15 + 16), Z_OK);
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(gz.data()));
  z.avail_in = static_cast<uInt>(gz.size());
  std::string out;
  int rc = Z_OK;
  while (rc == Z_OK) {
    char buf[4096];
    z.next_out = reinterpret_cast<Bytef*>(buf);
    z.avail_out = sizeof(buf);
    rc = inflate(&z, Z_NO_FLUSH);
    out.append(buf, sizeof(buf) - z.avail_out);
  }
  EXPECT_EQ(rc, Z_STREAM_END);
  inflateEnd(&z);
  return out;
}

unsigned HeaderChecksum(std::string header) {
  std::fill(header.begin() + 148, header.begin() + 156, ' ');
  unsigned sum = 0;
  for (char c : header) sum += static_cast<unsigned char>(c);
  return sum;
}

class FolderArchiveTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char dir[] = "/tmp/fedec_folder_archive_XXXXXX";
    ASSERT_NE(mkdtemp(dir), nullptr);
    dir_ = dir;
    std::filesystem::create_directory(dir_ + "/color");
    ASSERT_TRUE(base::WriteFileAtomically(dir_ + "/color/000000.png", std::string(700, 'x')).ok());
    ASSERT_TRUE(base::WriteFileAtomically(dir_ + "/data.csv", "color\n").ok());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(FolderArchiveTest, HoldsEveryEntryInSortedOrderWithValidHeaders) {
  StatusOr<Archive> archive = TarGzFolder(dir_);
  ASSERT_TRUE(archive.ok()) << archive.status();
  const std::string tar = Gunzip(archive->bytes);
  // color/ (512), color/000000.png (512 + 1024), data.csv (512 + 512), two zero blocks.
  ASSERT_EQ(tar.size(), 512u + 1536 + 1024 + 1024);
  EXPECT_EQ(archive->tar_bytes, tar.size());
  EXPECT_EQ(archive->files, 2u);
  const size_t offsets[] = {0, 512, 2048};
  const char* names[] = {"color/", "color/000000.png", "data.csv"};
  const char* sizes[] = {"00000000000", "00000001274", "00000000006"};  // Octal.
  for (int i = 0; i < 3; ++i) {
    const std::string header = tar.substr(offsets[i], 512);
    EXPECT_STREQ(header.c_str(), names[i]);
    EXPECT_EQ(header.substr(124, 11), sizes[i]);
    EXPECT_EQ(header.substr(257, 6), std::string("ustar\0", 6));
    EXPECT_EQ(std::stoul(header.substr(148, 6), nullptr, 8), HeaderChecksum(header)) << names[i];
  }
  EXPECT_EQ(tar.substr(1024, 700), std::string(700, 'x'));
  EXPECT_EQ(tar.substr(2560, 6), "color\n");
  EXPECT_EQ(tar.substr(tar.size() - 1024), std::string(1024, '\0'));
}

TEST_F(FolderArchiveTest, RefusesANameLongerThanUstarHolds) {
  ASSERT_TRUE(base::WriteFileAtomically(dir_ + "/" + std::string(120, 'n'), "x").ok());
  EXPECT_EQ(TarGzFolder(dir_).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fedec::bench_upload
