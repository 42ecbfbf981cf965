// WrapBlobBody: a weight blob (blob_format.h) around fuzzed body bytes, with the header's
// lengths and SHA-256 fixed up, so that the record decoder sees the fuzzer's bytes instead
// of stopping at the checksum. Shared by the blob_decoder and blob_stream targets, which
// read the same input format (mode byte, then the bytes).
//
// Thread-safety: a pure function.
#ifndef FEDEC_TESTS_FUZZ_FUZZ_BLOB_H_
#define FEDEC_TESTS_FUZZ_FUZZ_BLOB_H_

#include <string>
#include <string_view>

#include "proto_bin/blob_format.h"
#include "proto_bin/byte_io.h"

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

}  // namespace fedec::fuzz

#endif  // FEDEC_TESTS_FUZZ_FUZZ_BLOB_H_
