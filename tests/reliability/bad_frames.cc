#include "tests/reliability/bad_frames.h"

#include <zlib.h>

#include <random>

#include "common/base/check.h"
#include "proto_bin/zlib_codec.h"

namespace fedec::reliability {
namespace {

using proto::ErrorCode;
using proto::MessageType;

constexpr uint8_t kHello = static_cast<uint8_t>(MessageType::kHello);

std::string Le(uint64_t v, int bytes) {
  std::string out;
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  return out;
}

// The first bytes of a TLS 1.2 ClientHello record (what `openssl s_client` sends).
std::string TlsClientHello() {
  std::string hello = "\x16\x03\x01\x00\xa5\x01\x00\x00\xa1\x03\x03";
  hello += std::string(32, '\x42');  // client random
  hello += "\x00\x00\x20\xc0\x2b\xc0\x2f\x00\x9e\xcc\xa9";
  hello.resize(0xa5 + 5, '\0');
  return hello;
}

std::string Random(size_t n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::string s(n, '\0');
  for (char& c : s) c = static_cast<char>(rng());
  if (s.compare(0, 4, "FDEC") == 0) s[0] = 'x';
  return s;
}

// A JOIN body: u64 num_samples, f32arr16 of `floats` zeros (2 KiB for 512: compresses well).
std::string JoinBody(size_t floats) {
  return Le(10, 8) + Le(floats, 2) + std::string(4 * floats, '\0');
}

BadFrame Pre(std::string name, std::string group, std::string bytes, ErrorCode expected) {
  return {std::move(name), std::move(group), false,
          [bytes](RawConnection&) { return bytes; }, expected};
}

BadFrame Post(std::string name, std::string group,
              std::function<std::string(RawConnection&)> bytes, ErrorCode expected) {
  return {std::move(name), std::move(group), true, std::move(bytes), expected};
}

}  // namespace

std::string DeflateZeros(const std::string& prefix, uint64_t zeros) {
  z_stream z{};
  CHECK_EQ(deflateInit(&z, 9), Z_OK);
  std::string out;
  std::string zero_block(1 << 20, '\0');
  char buffer[1 << 16];
  auto pump = [&](const std::string& in, int flush) {
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
    z.avail_in = static_cast<uInt>(in.size());
    do {
      z.next_out = reinterpret_cast<Bytef*>(buffer);
      z.avail_out = sizeof(buffer);
      deflate(&z, flush);
      out.append(buffer, sizeof(buffer) - z.avail_out);
    } while (z.avail_out == 0);
  };
  pump(prefix, Z_NO_FLUSH);
  for (uint64_t left = zeros; left > 0;) {
    const uint64_t n = std::min<uint64_t>(left, zero_block.size());
    pump(zero_block.substr(0, n), Z_NO_FLUSH);
    left -= n;
  }
  pump("", Z_FINISH);
  deflateEnd(&z);
  return out;
}

uint64_t BombRatio() {
  static const uint64_t ratio = (256u << 20) / DeflateZeros("", 256u << 20).size();
  return ratio;
}

std::vector<BadFrame> BadFrameTable(uint64_t seed) {
  const std::string hello_body = Le(1, 1) + Le(1, 1) + Le(2, 2) + "r1" + std::string(32, '\7');
  std::vector<BadFrame> t;
  // A1, A9: lengths over the pre-auth cap (1 KiB) and absurd ones, before any payload.
  for (uint32_t len : {1009u, 1u << 31, 0xffffffffu}) {
    t.push_back(Pre("payload_len=" + std::to_string(len), "oversized",
                    FrameHeaderBytes(1, kHello, 0, len, len),
                    ErrorCode::kTooLarge));
  }
  // A1 post-auth: raw_len one past the chunk cap; payload_len 2^32-1.
  const uint32_t chunk_cap = proto::RawLenCap(MessageType::kUploadChunk);
  t.push_back(Post("chunk raw_len=cap+1", "oversized", [chunk_cap](RawConnection& c) {
    std::string f = c.SealFrame(MessageType::kUploadChunk, 0, "x", chunk_cap + 1);
    return f.substr(0, 16);  // The header alone must be refused.
  }, ErrorCode::kTooLarge));
  t.push_back(Post("chunk payload_len=2^32-1", "oversized", [](RawConnection& c) {
    std::string f = c.SealFrame(MessageType::kUploadChunk, 0, "x", 1);
    f.replace(8, 4, Le(0xffffffffu, 4));
    return f.substr(0, 16);
  }, ErrorCode::kTooLarge));
  // A2: foreign protocols and noise.
  t.push_back(Pre("HTTP GET", "foreign", "GET / HTTP/1.1\r\nHost: fedec\r\n\r\n",
                  ErrorCode::kProtocol));
  t.push_back(Pre("TLS ClientHello", "foreign", TlsClientHello(), ErrorCode::kProtocol));
  t.push_back(Pre("SSH banner", "foreign", "SSH-2.0-OpenSSH_9.2p1 Debian-2\r\n",
                  ErrorCode::kProtocol));
  t.push_back(Pre("4 KiB of zeros", "foreign", std::string(4096, '\0'), ErrorCode::kProtocol));
  t.push_back(Pre("1 KiB of noise", "foreign", Random(1024, seed), ErrorCode::kProtocol));
  // A3: version skew, unknown type, reserved bits, a HELLO of other versions only.
  t.push_back(Pre("header version 0", "version", PlainFrame(0, kHello, 0, hello_body, 38),
                  ErrorCode::kVersionUnsupported));
  t.push_back(Pre("header version 2", "version", PlainFrame(2, kHello, 0, hello_body, 38),
                  ErrorCode::kVersionUnsupported));
  t.push_back(Pre("HELLO for versions 2..3", "version",
                  PlainFrame(1, kHello, 0, Le(2, 1) + Le(3, 1) + hello_body.substr(2), 38),
                  ErrorCode::kVersionUnsupported));
  t.push_back(Pre("unknown type 0x7f", "version", PlainFrame(1, 0x7f, 0, hello_body, 38),
                  ErrorCode::kProtocol));
  t.push_back(Pre("reserved flag bit 5", "version", PlainFrame(1, kHello, 1 << 5, hello_body, 38),
                  ErrorCode::kProtocol));
  t.push_back(Pre("UPLOAD_BEGIN before AUTH", "version",
                  PlainFrame(1, static_cast<uint8_t>(MessageType::kUploadBegin), 0, "xx", 2),
                  ErrorCode::kUnauthenticated));
  // A6: zip bombs behind a valid key: a chunk declaring the cap that inflates to 256 MiB,
  // a JOIN declaring 2058 B that inflates to 1 MiB.
  const std::string chunk_bomb = DeflateZeros(Le(1, 8) + Le(0, 8) + Le(256u << 20, 4), 256u << 20);
  t.push_back(Post("chunk bomb 256 MiB (" + std::to_string((256u << 20) / chunk_bomb.size()) +
                       ":1)", "bomb", [chunk_bomb, chunk_cap](RawConnection& c) {
    return c.SealFrame(MessageType::kUploadChunk, proto::kFlagCompressed, chunk_bomb, chunk_cap);
  }, ErrorCode::kBadPayload));
  const std::string join_bomb = DeflateZeros(JoinBody(0).substr(0, 10), 1 << 20);
  t.push_back(Post("JOIN bomb 1 MiB", "bomb", [join_bomb](RawConnection& c) {
    return c.SealFrame(MessageType::kJoin, proto::kFlagCompressed, join_bomb, 2058);
  }, ErrorCode::kBadPayload));
  // A7: raw_len one short, one long, and trailing bytes after Z_STREAM_END.
  const std::string join = JoinBody(512);
  const std::string join_z = proto::Deflate(join);
  for (int delta : {-1, +1}) {
    t.push_back(Post(std::string("JOIN raw_len ") + (delta < 0 ? "-1" : "+1"), "mismatch",
                     [join, join_z, delta](RawConnection& c) {
      return c.SealFrame(MessageType::kJoin, proto::kFlagCompressed, join_z,
                         static_cast<uint32_t>(static_cast<int>(join.size()) + delta));
    }, ErrorCode::kBadPayload));
  }
  t.push_back(Post("JOIN trailing bytes", "mismatch", [join, join_z](RawConnection& c) {
    return c.SealFrame(MessageType::kJoin, proto::kFlagCompressed, join_z + "tail",
                       static_cast<uint32_t>(join.size()));
  }, ErrorCode::kBadPayload));
  t.push_back(Post("JOIN uncompressed, raw_len != stored", "mismatch", [join](RawConnection& c) {
    return c.SealFrame(MessageType::kJoin, 0, join, static_cast<uint32_t>(join.size() - 1));
  }, ErrorCode::kProtocol));
  // A5 behind a key: a valid frame's header, then garbage where its payload should be.
  t.push_back(Post("garbage after a header", "desync", [seed](RawConnection& c) {
    std::string f = c.SealFrame(MessageType::kStatusRequest, 0, "", 0);
    return f.substr(0, 16) + Random(16, seed) + Random(1024, seed + 1);
  }, ErrorCode::kUnauthenticated));
  return t;
}

}  // namespace fedec::reliability
