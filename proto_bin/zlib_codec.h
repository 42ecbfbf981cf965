// zlib compression with a bounded inflate, the defence against decompression bombs
// (RELIABILITY.md A6, A7): InflateExact produces at most `raw_len` bytes, into a buffer
// allocated once at that size (which the caller has already checked against its cap), and
// accepts the input only if it is one complete zlib stream that inflates to exactly
// `raw_len` bytes with nothing after its end.
//
// Thread-safety: pure functions.
#ifndef FEDEC_PROTO_BIN_ZLIB_CODEC_H_
#define FEDEC_PROTO_BIN_ZLIB_CODEC_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "common/base/statusor.h"

namespace fedec::proto {

// A zlib stream (RFC 1950) of `data` at `level` (0-9; 1 fastest, 9 smallest).
std::string Deflate(std::string_view data, int level = 6);

// Inflates `compressed` into exactly `raw_len` bytes. Errors (INVALID_ARGUMENT) for a
// corrupt stream, a stream that ends short of raw_len, one that would produce more than
// raw_len (stopped after one byte past it), and trailing bytes after the stream's end.
// REQUIRES: raw_len was checked against the caller's cap.
StatusOr<std::string> InflateExact(std::string_view compressed, uint64_t raw_len);

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_ZLIB_CODEC_H_
