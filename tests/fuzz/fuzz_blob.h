// The input format the blob_decoder and blob_stream targets share: byte 0 = mode, then
// the bytes. Mode bit 0 clear: the bytes are a whole blob. Set: they are a raw blob body,
// wrapped in a valid header (lengths and SHA-256 fixed up, bit 1 the compressed flag) so
// that the record decoder sees the fuzzer's bytes instead of stopping at the checksum.
// Bits 2-7 are the target's own. The decode caps are lowered (64 MiB body, 4 M elements)
// so that a run stays within -malloc_limit_mb=256.
//
// Thread-safety: a pure function.
#ifndef FEDEC_TESTS_FUZZ_FUZZ_BLOB_H_
#define FEDEC_TESTS_FUZZ_FUZZ_BLOB_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "proto_bin/blob_format.h"
#include "proto_bin/byte_io.h"
#include "tests/fuzz/fuzz_input.h"

namespace fedec::fuzz {

inline std::string WrapBlobBody(std::string_view body, bool compressed) {
  std::string blob(proto::kBlobMagic, 4);
  proto::ByteWriter w(&blob);
  w.U8(proto::kBlobVersion);
  w.U8(compressed ? 1 : 0);
  w.U16(0);
  w.U64(0);
  w.U64(body.size());
  w.U64(body.size());
  auto digest = proto::Sha256Of(body);
  w.Bytes(std::string_view(reinterpret_cast<const char*>(digest.data()), digest.size()));
  w.Bytes(body);
  return blob;
}

struct FuzzBlob {
  uint8_t mode = 0;
  std::string blob;
};

inline FuzzBlob ReadFuzzBlob(FuzzInput& input) {
  FuzzBlob out;
  out.mode = input.Byte();
  out.blob =
      (out.mode & 1) ? WrapBlobBody(input.rest(), (out.mode >> 1) & 1) : std::string(input.rest());
  return out;
}

inline proto::BlobDecodeOptions FuzzBlobOptions() {
  proto::BlobDecodeOptions options;
  options.max_raw_body_bytes = 64 << 20;
  options.max_total_elements = 4 << 20;
  return options;
}

}  // namespace fedec::fuzz

#endif  // FEDEC_TESTS_FUZZ_FUZZ_BLOB_H_
