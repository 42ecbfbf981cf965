// Helpers shared by the proto_bin tests: hex, crafted frames and a pair of sealed codecs.
#ifndef FEDEC_TESTS_PROTO_BIN_TEST_UTIL_H_
#define FEDEC_TESTS_PROTO_BIN_TEST_UTIL_H_

#include <string>
#include <string_view>
#include <vector>

#include "proto_bin/frame.h"
#include "proto_bin/frame_cipher.h"
#include "proto_bin/message_codec.h"

namespace fedec::proto::testing {

inline std::string Hex(std::string_view bytes) {
  static const char* kDigits = "0123456789abcdef";
  std::string out;
  for (unsigned char c : bytes) {
    out.push_back(kDigits[c >> 4]);
    out.push_back(kDigits[c & 15]);
  }
  return out;
}

inline std::string Unhex(std::string_view hex) {
  std::string out;
  for (size_t i = 0; i + 1 < hex.size(); i += 2) {
    out.push_back(static_cast<char>(std::stoi(std::string(hex.substr(i, 2)), nullptr, 16)));
  }
  return out;
}

inline SessionKey TestKey(uint8_t seed = 0) {
  SessionKey k{};
  for (size_t i = 0; i < k.size(); ++i) k[i] = static_cast<uint8_t>(i + seed);
  return k;
}

// A header with the given fields, for crafting bad frames.
inline std::string Header(MessageType type, uint16_t flags, uint32_t payload_len,
                          uint32_t raw_len, uint8_t version = kProtocolVersion) {
  std::string out;
  AppendFrameHeader(FrameHeader{version, type, flags, payload_len, raw_len}, &out);
  return out;
}

// A sealed frame with an arbitrary header and stored payload, as a hostile but
// key-holding peer could send (to reach the checks behind authentication).
inline std::string SealedFrame(FrameCipher& cipher, MessageType type, uint16_t flags,
                               std::string_view stored, uint32_t raw_len) {
  std::string out = Header(type, flags | kFlagEncrypted,
                           static_cast<uint32_t>(stored.size() + kAeadTagBytes), raw_len);
  const std::string header = out;
  cipher.Seal(header, stored, &out);
  return out;
}

// Feeds every byte (in pieces of at most `step`) until the reader fails, and returns the
// messages it produced.
inline std::vector<Message> FeedAll(MessageReader& reader, std::string_view bytes,
                                    size_t step = size_t{1} << 30) {
  std::vector<Message> out;
  while (!reader.failed()) {
    if (auto m = reader.TakeMessage()) {
      out.push_back(std::move(*m));
      continue;
    }
    if (bytes.empty()) break;
    StatusOr<size_t> used = reader.Feed(bytes.substr(0, step));
    if (!used.ok()) break;
    bytes.remove_prefix(*used);
  }
  return out;
}

}  // namespace fedec::proto::testing

#endif  // FEDEC_TESTS_PROTO_BIN_TEST_UTIL_H_
