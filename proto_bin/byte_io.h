// ByteWriter / ByteReader: little-endian fixed-width encoding of integers, floats,
// length-prefixed strings and byte runs, the vocabulary every proto_bin format is
// written in (LevelDB's util/coding.h is the model).
//
// ByteReader never reads past its input: every read checks the remaining length first
// and, on a short input, leaves the reader failed (ok() == false) and returns zero
// values, so a decoder can read a whole record and check ok() once at the end. Lengths
// read from the input are compared with the remaining bytes before anything is copied.
//
// Thread-safety: value types; one thread per object.
#ifndef FEDEC_PROTO_BIN_BYTE_IO_H_
#define FEDEC_PROTO_BIN_BYTE_IO_H_

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace fedec::proto {

class ByteWriter {
 public:
  explicit ByteWriter(std::string* out) : out_(out) {}

  void U8(uint8_t v) { out_->push_back(static_cast<char>(v)); }
  void U16(uint16_t v) { Fixed(v, 2); }
  void U32(uint32_t v) { Fixed(v, 4); }
  void U64(uint64_t v) { Fixed(v, 8); }
  void I32(int32_t v) { Fixed(static_cast<uint32_t>(v), 4); }
  void I64(int64_t v) { Fixed(static_cast<uint64_t>(v), 8); }
  void F32(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, 4);
    Fixed(bits, 4);
  }
  void Bytes(std::string_view bytes) { out_->append(bytes); }
  // u16 length, then the bytes. REQUIRES: s.size() <= 65535.
  void String16(std::string_view s);
  // u32 length, then the bytes. REQUIRES: s.size() <= 2^32 - 1.
  void Bytes32(std::string_view s);
  // u16 count, then count f32. REQUIRES: v.size() <= 65535.
  void FloatArray16(const std::vector<float>& v);

 private:
  void Fixed(uint64_t v, int width) {
    for (int i = 0; i < width; ++i) out_->push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  }
  std::string* out_;
};

class ByteReader {
 public:
  explicit ByteReader(std::string_view in) : in_(in) {}

  uint8_t U8() { return static_cast<uint8_t>(Fixed(1)); }
  uint16_t U16() { return static_cast<uint16_t>(Fixed(2)); }
  uint32_t U32() { return static_cast<uint32_t>(Fixed(4)); }
  uint64_t U64() { return Fixed(8); }
  int32_t I32() { return static_cast<int32_t>(static_cast<uint32_t>(Fixed(4))); }
  int64_t I64() { return static_cast<int64_t>(Fixed(8)); }
  float F32() {
    uint32_t bits = U32();
    float v;
    std::memcpy(&v, &bits, 4);
    return v;
  }
  // n raw bytes (a view into the input); empty and failed if fewer remain.
  std::string_view Bytes(uint64_t n);
  // A u16-prefixed string of at most max_len bytes (longer fails the reader).
  std::string String16(size_t max_len);
  // A u32-prefixed byte run of at most max_len bytes.
  std::string_view Bytes32(uint64_t max_len);
  // A u16-counted f32 array of at most max_count floats.
  std::vector<float> FloatArray16(size_t max_count);

  bool ok() const { return ok_; }
  size_t remaining() const { return in_.size() - pos_; }
  size_t position() const { return pos_; }
  // True when every byte was consumed and no read failed.
  bool AtCleanEnd() const { return ok_ && pos_ == in_.size(); }
  void Fail() { ok_ = false; }

 private:
  uint64_t Fixed(int width);
  std::string_view in_;
  size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_BYTE_IO_H_
