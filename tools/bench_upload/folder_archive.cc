#include "tools/bench_upload/folder_archive.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <vector>

#include "common/base/check.h"
#include "common/base/files.h"
#include "fmt/format.h"

namespace fedec::bench_upload {
namespace {

namespace fs = std::filesystem;
constexpr size_t kBlock = 512;

void PutOctal(char* field, size_t width, uint64_t value) {
  // width - 1 octal digits and a NUL, as tar writes them.
  const std::string digits = fmt::format("{:0{}o}", value, width - 1);
  std::memcpy(field, digits.data(), width - 1);
  field[width - 1] = '\0';
}

std::string UstarHeader(const std::string& name, uint64_t size, bool directory) {
  std::string h(kBlock, '\0');
  std::memcpy(h.data(), name.data(), name.size());
  PutOctal(&h[100], 8, directory ? 0755 : 0644);
  PutOctal(&h[108], 8, 0);
  PutOctal(&h[116], 8, 0);
  PutOctal(&h[124], 12, size);
  PutOctal(&h[136], 12, 0);
  h[156] = directory ? '5' : '0';
  std::memcpy(&h[257], "ustar", 6);  // With its NUL.
  std::memcpy(&h[263], "00", 2);
  std::memset(&h[148], ' ', 8);  // The checksum counts its own field as spaces.
  unsigned sum = 0;
  for (char c : h) sum += static_cast<unsigned char>(c);
  PutOctal(&h[148], 7, sum);
  h[155] = ' ';
  return h;
}

// Streams bytes through one gzip deflater into `out`.
class Gzip {
 public:
  explicit Gzip(int level) {
    CHECK_EQ(deflateInit2(&z_, level, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
  }
  ~Gzip() { deflateEnd(&z_); }
  void Write(std::string_view bytes, bool finish, std::string* out) {
    z_.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
    z_.avail_in = static_cast<uInt>(bytes.size());
    int rc;
    do {
      char buf[64 * 1024];
      z_.next_out = reinterpret_cast<Bytef*>(buf);
      z_.avail_out = sizeof(buf);
      rc = deflate(&z_, finish ? Z_FINISH : Z_NO_FLUSH);
      CHECK(rc != Z_STREAM_ERROR);
      out->append(buf, sizeof(buf) - z_.avail_out);
    } while (z_.avail_out == 0 || (finish && rc != Z_STREAM_END));
  }

 private:
  z_stream z_{};
};

}  // namespace

StatusOr<Archive> TarGzFolder(const std::string& dir, int zlib_level) {
  std::vector<fs::path> entries;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_directory() || it->is_regular_file()) entries.push_back(it->path());
  }
  if (ec) return ErrnoToStatus(ec.value(), "listing " + dir);
  std::sort(entries.begin(), entries.end());
  Archive archive;
  Gzip gzip(zlib_level);
  for (const fs::path& path : entries) {
    const bool directory = fs::is_directory(path);
    std::string name = fs::relative(path, dir).generic_string() + (directory ? "/" : "");
    if (name.size() > 99) {
      return InvalidArgumentError(
          fmt::format("archiving {}: path {} is over the 99 bytes of a ustar name", dir, name));
    }
    std::string contents;
    if (!directory) {
      ASSIGN_OR_RETURN(contents, base::ReadFile(path.string()));
    }
    std::string record = UstarHeader(name, contents.size(), directory) + contents;
    record.resize((record.size() + kBlock - 1) / kBlock * kBlock, '\0');
    archive.tar_bytes += record.size();
    archive.files += directory ? 0 : 1;
    gzip.Write(record, false, &archive.bytes);
  }
  const std::string trailer(2 * kBlock, '\0');
  archive.tar_bytes += trailer.size();
  gzip.Write(trailer, true, &archive.bytes);
  return archive;
}

}  // namespace fedec::bench_upload
