// Writes the seed corpus of the fuzz targets (valid frames and blobs in the targets'
// input formats) into corpus/frame_decoder and corpus/blob_decoder under the given
// directory. Run once by hand; its output is committed:
//   build/tests/fuzz/make_fuzz_seeds tests/fuzz
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/tensor/model_state.h"
#include "proto_bin/blob_format.h"
#include "proto_bin/byte_io.h"
#include "proto_bin/message_codec.h"
#include "proto_bin/zlib_codec.h"

namespace {

using namespace fedec::proto;

void Write(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

SessionKey TestKey() {
  SessionKey k{};
  for (size_t i = 0; i < k.size(); ++i) k[i] = static_cast<uint8_t>(i);
  return k;
}

// A mode-2 record: [type][flags][raw_len][n][stored].
std::string Record(const Message& m, bool compress) {
  std::string body = EncodeBody(m);
  std::string stored = compress ? Deflate(body) : body;
  std::string out;
  ByteWriter w(&out);
  w.U8(static_cast<uint8_t>(TypeOf(m)));
  w.U8(compress ? kFlagCompressed : 0);
  w.U32(static_cast<uint32_t>(body.size()));
  w.U16(static_cast<uint16_t>(stored.size()));
  w.Bytes(stored);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return std::fprintf(stderr, "usage: make_fuzz_seeds DIR\n"), 2;
  const std::filesystem::path frames = std::filesystem::path(argv[1]) / "corpus/frame_decoder";
  const std::filesystem::path blobs = std::filesystem::path(argv[1]) / "corpus/blob_decoder";
  std::filesystem::create_directories(frames);
  std::filesystem::create_directories(blobs);
  MessageWriter plain;
  Nonce nonce{};
  Write(frames / "hello", std::string("\0\0", 2) + plain.Encode(Hello{1, 1, "r1", nonce}));
  Write(frames / "hello_bytewise", std::string("\0\1", 2) + plain.Encode(Hello{1, 1, "r1", nonce}));
  Write(frames / "error", std::string("\0\0", 2) + plain.Encode(Error{ErrorCode::kBusy, "busy"}));
  MessageWriter sealed;
  sealed.StartEncryption(TestKey());
  Write(frames / "sealed_stream",
        std::string("\1\0", 2) + sealed.Encode(Heartbeat{1}) +
            sealed.Encode(UploadChunk{2, 0, std::string(300, 'a')}));
  std::vector<Message> messages = {
      UploadBegin{3, "r1", 100, std::vector<float>(8, 0.5f), {}, 1000, 65536},
      UploadChunk{3, 0, "chunk bytes"}, ChunkAck{3, 11}, ModelRequest{2},
      ModelMsg{3, 1, "blob"}, Join{50, std::vector<float>(16, 0.25f)}, StatusRequest{},
      StatusReply{"{\"round\": 3}"}, Heartbeat{123}, Error{ErrorCode::kStaleRound, "stale"}};
  int i = 0;
  for (const Message& m : messages) {
    Write(frames / ("valid_mac_" + std::to_string(i++)),
          std::string("\2\0", 2) + Record(m, false) + Record(m, true));
  }
  fedec::tensor::ModelState model;
  model.tensors.push_back({"w", {4, 300}, std::vector<float>(1200, 0.125f), true});
  model.tensors.push_back({"b", {4}, {1, 2, 3, 4}, true});
  for (uint8_t c = 0; c <= 5; ++c) {
    BlobEncodeOptions o;
    o.codec = static_cast<TensorCodec>(c);
    std::string blob = EncodeBlob(model, BlobKind::kUpdate, 1, o);
    Write(blobs / ("blob_" + TensorCodecName(o.codec)), std::string("\0", 1) + blob);
    o.zlib_level = 0;
    std::string raw = EncodeBlob(model, BlobKind::kFull, 0, o);
    Write(blobs / ("body_" + TensorCodecName(o.codec)), std::string("\1", 1) + raw.substr(kBlobHeaderBytes));
  }
  // server_session: records behind the session key, as the robot "r1" would send them to a
  // server whose layout is one tensor "w" of 3 floats and whose embeddings have 4 floats.
  const std::filesystem::path session = std::filesystem::path(argv[1]) / "corpus/server_session";
  std::filesystem::create_directories(session);
  fedec::tensor::ModelState tiny;
  tiny.tensors.push_back({"w", {3}, {0.5f, -1, 2}, true});
  const std::string tiny_blob = EncodeBlob(tiny, BlobKind::kFull, 0);
  UploadBegin begin{1, "r1", 100, {1, 0, 0, 0}, Sha256Of(tiny_blob), tiny_blob.size(), 64};
  std::string upload = Record(begin, false);
  for (size_t off = 0; off < tiny_blob.size(); off += 64) {
    upload += Record(UploadChunk{1, off, tiny_blob.substr(off, 64)}, off % 128 == 0);
  }
  Write(session / "upload", upload + Record(StatusRequest{}, false));
  Write(session / "status", Record(StatusRequest{}, false) + Record(Heartbeat{7}, false));
  Write(session / "join", Record(Join{10, {1, 0, 0, 0}}, true));
  Write(session / "model_request", Record(ModelRequest{0}, false));
  Write(session / "begin_only", Record(begin, true));
  std::printf("wrote seeds under %s\n", argv[1]);
  return 0;
}
