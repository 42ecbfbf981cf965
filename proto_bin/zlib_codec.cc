#include "proto_bin/zlib_codec.h"

#include <zlib.h>

#include <limits>

#include "common/base/check.h"
#include "fmt/format.h"

namespace fedec::proto {
namespace {

// Feeds `in` to the stream in pieces zlib's uInt can hold.
void SetInput(z_stream& zs, std::string_view in, size_t* fed) {
  size_t piece = std::min<size_t>(in.size() - *fed, std::numeric_limits<uInt>::max());
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data() + *fed));
  zs.avail_in = static_cast<uInt>(piece);
  *fed += piece;
}

}  // namespace

std::string Deflate(std::string_view data, int level) {
  z_stream zs{};
  CHECK_EQ(deflateInit(&zs, level), Z_OK);
  std::string out(deflateBound(&zs, data.size()), '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  CHECK_LE(data.size(), std::numeric_limits<uInt>::max());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  CHECK_EQ(deflate(&zs, Z_FINISH), Z_STREAM_END);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

StatusOr<std::string> InflateExact(std::string_view compressed, uint64_t raw_len) {
  CHECK_LE(raw_len, std::numeric_limits<uInt>::max());
  std::string out(raw_len, '\0');
  z_stream zs{};
  CHECK_EQ(inflateInit(&zs), Z_OK);
  size_t fed = 0;
  SetInput(zs, compressed, &fed);
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(raw_len);
  int rc = Z_OK;
  char spill = 0;  // One byte beyond raw_len, to tell "ends exactly" from "goes on".
  bool spilled = false;
  while (true) {
    rc = inflate(&zs, Z_NO_FLUSH);
    if (rc == Z_STREAM_END || (rc != Z_OK && rc != Z_BUF_ERROR)) break;
    if (zs.avail_in == 0 && fed < compressed.size()) {
      SetInput(zs, compressed, &fed);
      continue;
    }
    if (zs.avail_out == 0 && !spilled) {
      zs.next_out = reinterpret_cast<Bytef*>(&spill);
      zs.avail_out = 1;
      spilled = true;
      continue;
    }
    break;  // No progress possible: input exhausted or output past raw_len.
  }
  const uint64_t produced = zs.total_out;
  const size_t unused_in = zs.avail_in + (compressed.size() - fed);
  inflateEnd(&zs);
  if (produced > raw_len) {
    return InvalidArgumentError(
        fmt::format("inflate: stream inflates past the declared raw_len {}", raw_len));
  }
  if (rc != Z_STREAM_END) {
    if (rc == Z_DATA_ERROR || rc == Z_NEED_DICT || rc == Z_MEM_ERROR) {
      return InvalidArgumentError(fmt::format("inflate: corrupt zlib stream (zlib error {})", rc));
    }
    return InvalidArgumentError(fmt::format(
        "inflate: stream ends after {} of the declared {} bytes", produced, raw_len));
  }
  if (produced != raw_len) {
    return InvalidArgumentError(fmt::format(
        "inflate: stream inflates to {} bytes, not the declared raw_len {}", produced, raw_len));
  }
  if (unused_in != 0) {
    return InvalidArgumentError(
        fmt::format("inflate: {} trailing bytes after the end of the zlib stream", unused_in));
  }
  return out;
}

}  // namespace fedec::proto
