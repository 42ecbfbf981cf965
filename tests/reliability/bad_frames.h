// BadFrames: the byte strings of RELIABILITY.md section A, each with the answer
// PROTOCOL.md §7 prescribes: foreign protocols (HTTP, a TLS ClientHello, an SSH banner,
// zeros, noise), lying lengths, version skew, unknown types, reserved bits, and, behind a
// valid key, zip bombs and raw_len mismatches.
//
// Thread-safety: pure functions.
#ifndef FEDEC_TESTS_RELIABILITY_BAD_FRAMES_H_
#define FEDEC_TESTS_RELIABILITY_BAD_FRAMES_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "proto_bin/frame.h"
#include "tests/reliability/raw_wire.h"

namespace fedec::reliability {

struct BadFrame {
  std::string name;
  std::string group;           // "oversized", "foreign", "version", "bomb", "mismatch".
  bool needs_auth = false;     // Sent after a valid handshake (sealed with the real key).
  // The bytes to send on `conn` (which is authenticated when needs_auth).
  std::function<std::string(RawConnection& conn)> bytes;
  proto::ErrorCode expected;
};

std::vector<BadFrame> BadFrameTable(uint64_t seed);
// The inflate ratio of the 256 MiB chunk bomb in the table (zlib level 9: ~1029:1).
uint64_t BombRatio();

// A zlib stream of `prefix` followed by `zeros` zero bytes (deflated in 1 MiB pieces, so
// a 256 MiB bomb never exists uncompressed in memory).
std::string DeflateZeros(const std::string& prefix, uint64_t zeros);

}  // namespace fedec::reliability

#endif  // FEDEC_TESTS_RELIABILITY_BAD_FRAMES_H_
