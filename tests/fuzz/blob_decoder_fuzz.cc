// libFuzzer target: the weight-blob decoder.
//
// Input: tests/fuzz/fuzz_blob.h's format (a mode byte, then a blob or a raw blob body).
#include <cstddef>
#include <cstdint>
#include <string>

#include "proto_bin/blob_format.h"
#include "tests/fuzz/fuzz_blob.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fedec::fuzz::FuzzInput input(data, size);
  const fedec::fuzz::FuzzBlob in = fedec::fuzz::ReadFuzzBlob(input);
  auto decoded = fedec::proto::DecodeBlob(in.blob, fedec::fuzz::FuzzBlobOptions());
  (void)decoded;
  return 0;
}
