#include "common/data/png_header.h"

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "fmt/format.h"

namespace fedec::data {
namespace {

uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}

}  // namespace

int PngHeader::channels() const {
  switch (color_type) {
    case 0:
      return 1;
    case 2:
      return 3;
    case 4:
      return 2;
    case 6:
      return 4;
    default:
      return 0;
  }
}

StatusOr<PngHeader> ReadPngHeader(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return ErrnoToStatus(errno, fmt::format("opening '{}'", path));
  std::array<unsigned char, 26> b{};
  size_t got = std::fread(b.data(), 1, b.size(), f);
  std::fclose(f);
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (got < 8 || std::memcmp(b.data(), kSignature, 8) != 0) {
    return InvalidArgumentError(fmt::format("'{}' is not a PNG file (bad signature)", path));
  }
  if (got < b.size() || std::memcmp(b.data() + 12, "IHDR", 4) != 0 ||
      BigEndian32(b.data() + 8) != 13) {
    return InvalidArgumentError(fmt::format("'{}': truncated or missing PNG IHDR", path));
  }
  PngHeader h;
  h.width = BigEndian32(b.data() + 16);
  h.height = BigEndian32(b.data() + 20);
  h.bit_depth = b[24];
  h.color_type = b[25];
  return h;
}

}  // namespace fedec::data
