#include "proto_bin/byte_io.h"

#include "common/base/check.h"

namespace fedec::proto {

void ByteWriter::String16(std::string_view s) {
  CHECK_LE(s.size(), 0xffffu);
  U16(static_cast<uint16_t>(s.size()));
  Bytes(s);
}

void ByteWriter::Bytes32(std::string_view s) {
  CHECK_LE(s.size(), 0xffffffffu);
  U32(static_cast<uint32_t>(s.size()));
  Bytes(s);
}

void ByteWriter::FloatArray16(const std::vector<float>& v) {
  CHECK_LE(v.size(), 0xffffu);
  U16(static_cast<uint16_t>(v.size()));
  for (float x : v) F32(x);
}

uint64_t ByteReader::Fixed(int width) {
  if (!ok_ || remaining() < static_cast<size_t>(width)) {
    ok_ = false;
    return 0;
  }
  uint64_t v = 0;
  for (int i = 0; i < width; ++i) {
    v |= static_cast<uint64_t>(static_cast<uint8_t>(in_[pos_ + i])) << (8 * i);
  }
  pos_ += width;
  return v;
}

std::string_view ByteReader::Bytes(uint64_t n) {
  if (!ok_ || n > remaining()) {
    ok_ = false;
    return {};
  }
  std::string_view out = in_.substr(pos_, n);
  pos_ += n;
  return out;
}

std::string ByteReader::String16(size_t max_len) {
  uint16_t n = U16();
  if (n > max_len) {
    ok_ = false;
    return {};
  }
  return std::string(Bytes(n));
}

std::string_view ByteReader::Bytes32(uint64_t max_len) {
  uint32_t n = U32();
  if (n > max_len) {
    ok_ = false;
    return {};
  }
  return Bytes(n);
}

std::vector<float> ByteReader::FloatArray16(size_t max_count) {
  uint16_t n = U16();
  if (n > max_count || static_cast<size_t>(n) * 4 > remaining()) {
    ok_ = false;
    return {};
  }
  std::vector<float> v(n);
  for (auto& x : v) x = F32();
  return v;
}

}  // namespace fedec::proto
