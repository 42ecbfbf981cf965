#include "proto_bin/byte_shuffle.h"

#include "common/base/check.h"

namespace fedec::proto {

std::string ShuffleBytes(std::string_view data, size_t width) {
  CHECK_GT(width, 0u);
  std::string out(data);
  const size_t n = data.size() / width;
  for (size_t i = 0; i < n; ++i) {
    for (size_t b = 0; b < width; ++b) out[b * n + i] = data[i * width + b];
  }
  return out;
}

std::string UnshuffleBytes(std::string_view data, size_t width) {
  CHECK_GT(width, 0u);
  std::string out(data);
  const size_t n = data.size() / width;
  for (size_t i = 0; i < n; ++i) {
    for (size_t b = 0; b < width; ++b) out[i * width + b] = data[b * n + i];
  }
  return out;
}

}  // namespace fedec::proto
