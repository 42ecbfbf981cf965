// libFuzzer target: the whole receive pipeline (FrameDecoder, FrameCipher, bounded inflate,
// body decoding) fed with hostile bytes in hostile pieces.
//
// Input: byte 0 = mode, byte 1 = feed piece size (0 means all at once), then the stream.
//   mode % 3 == 0  pre-authentication: the stream as a peer would send it.
//   mode % 3 == 1  post-authentication with the test key: the stream as is (almost every
//                  frame fails its tag; this covers the header checks and the cipher).
//   mode % 3 == 2  post-authentication, valid MAC: the stream is a list of
//                  [u8 type][u8 flags][u32 raw_len][u16 n][n stored bytes] records, each
//                  sealed with the test key as a key-holding peer would, so that inflate
//                  and the body decoders see fuzzed input behind a valid tag.
#include <cstddef>
#include <cstdint>
#include <string>

#include "proto_bin/byte_io.h"
#include "proto_bin/frame.h"
#include "proto_bin/frame_cipher.h"
#include "proto_bin/message_codec.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

using namespace fedec::proto;

SessionKey TestKey() {
  SessionKey k{};
  for (size_t i = 0; i < k.size(); ++i) k[i] = static_cast<uint8_t>(i);
  return k;
}

std::string SealRecords(std::string_view records) {
  FrameCipher cipher(TestKey());
  ByteReader r(records);
  std::string out;
  while (r.ok() && r.remaining() >= 8) {
    const uint8_t type = r.U8();
    const uint16_t flags = static_cast<uint16_t>(r.U8() & kFlagCompressed) | kFlagEncrypted;
    const uint32_t raw_len = r.U32();
    const size_t n = r.U16();  // Read before remaining(): the order matters.
    std::string_view stored = r.Bytes(std::min(n, r.remaining()));
    FrameHeader h{kProtocolVersion, static_cast<MessageType>(type), flags,
                  static_cast<uint32_t>(stored.size() + kAeadTagBytes), raw_len};
    std::string header;
    AppendFrameHeader(h, &header);
    out += header;
    cipher.Seal(header, stored, &out);
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fedec::fuzz::FuzzInput input(data, size);
  const uint8_t mode = input.Byte() % 3;
  const size_t piece = input.Byte();
  std::string stream = mode == 2 ? SealRecords(input.rest()) : std::string(input.rest());
  MessageReader reader;
  if (mode != 0) reader.StartEncryption(TestKey());
  std::string_view rest = stream;
  while (!reader.failed()) {
    if (reader.TakeMessage()) continue;
    if (rest.empty()) break;
    auto used = reader.Feed(piece == 0 ? rest : rest.substr(0, piece));
    if (!used.ok()) break;
    rest.remove_prefix(*used);
  }
  return 0;
}
