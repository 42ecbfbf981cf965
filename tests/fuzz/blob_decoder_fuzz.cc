// libFuzzer target: the weight-blob decoder.
//
// Input: byte 0 = mode, then the bytes.
//   mode even: the bytes are a whole blob, decoded as read from a file or the wire.
//   mode odd:  the bytes are a raw blob body; the target wraps it in a valid header
//              (lengths and SHA-256 fixed up) so that the record decoder sees fuzzed input.
// Caps are lowered (64 MiB body, 4 M elements) so that a run stays within
// -malloc_limit_mb=256.
#include <cstddef>
#include <cstdint>
#include <string>

#include "proto_bin/blob_format.h"
#include "tests/fuzz/fuzz_blob.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace fedec::proto;
  fedec::fuzz::FuzzInput input(data, size);
  const uint8_t mode = input.Byte();
  const std::string blob = (mode & 1) ? fedec::fuzz::WrapBlobBody(input.rest(), (mode >> 1) & 1)
                                      : std::string(input.rest());
  BlobDecodeOptions options;
  options.max_raw_body_bytes = 64 << 20;
  options.max_total_elements = 4 << 20;
  auto decoded = DecodeBlob(blob, options);
  (void)decoded;
  return 0;
}
