#include "proto_bin/upload.h"

#include <algorithm>
#include <chrono>
#include <deque>

#include "common/base/check.h"
#include "fmt/format.h"
#include "proto_bin/blob_format.h"

namespace fedec::proto {
namespace {

// The next CHUNK_ACK of `round`, skipping heartbeats; ERROR becomes its Status.
StatusOr<ChunkAck> ReceiveAck(Session& session, uint64_t round) {
  while (true) {
    ASSIGN_OR_RETURN(Message m, session.Receive());
    if (std::holds_alternative<Heartbeat>(m)) continue;
    if (auto* e = std::get_if<Error>(&m)) {
      return ErrorCodeToStatus(e->code, fmt::format("server refused the upload of round {}: {} {}",
                                                    round, ErrorCodeName(e->code), e->text));
    }
    auto* ack = std::get_if<ChunkAck>(&m);
    if (ack == nullptr || ack->round != round) {
      std::string what =
          ack ? fmt::format("CHUNK_ACK for round {}", ack->round) : MessageTypeName(TypeOf(m));
      session.Abort(ErrorCode::kProtocol, "expected CHUNK_ACK for round " + std::to_string(round));
      return InvalidArgumentError(
          fmt::format("upload of round {}: expected its CHUNK_ACK, got {}", round, what));
    }
    return *ack;
  }
}

Status BadAck(Session& session, const std::string& why) {
  session.Abort(ErrorCode::kProtocol, why);
  return InvalidArgumentError(why);
}

}  // namespace

UploadBegin MakeUploadBegin(uint64_t round, const std::string& robot_id, uint64_t num_samples,
                            std::vector<float> embedding, std::string_view blob,
                            uint32_t chunk_size_bytes) {
  CHECK(IsValidRobotId(robot_id)) << robot_id;
  CHECK_LE(embedding.size(), kMaxEmbeddingFloats);
  CHECK(chunk_size_bytes > 0 && chunk_size_bytes <= kMaxChunkBytes) << chunk_size_bytes;
  return UploadBegin{round,          robot_id,    num_samples,     std::move(embedding),
                     Sha256Of(blob), blob.size(), chunk_size_bytes};
}

StatusOr<UploadResult> SendUpload(Session& session, const UploadBegin& begin, std::string_view blob,
                                  const UploadProgressFn& progress, const UploadOptions& options) {
  CHECK_EQ(begin.total_bytes, blob.size());
  CHECK_GE(options.window_chunks, 1);
  UploadResult local;
  UploadResult& result = options.partial ? *options.partial : local;
  result = UploadResult{};
  const auto start = std::chrono::steady_clock::now();
  RETURN_IF_ERROR(session.Send(begin));
  ASSIGN_OR_RETURN(ChunkAck ack, ReceiveAck(session, begin.round));
  if (ack.durable_bytes > begin.total_bytes) {
    return BadAck(session, fmt::format("server holds {} bytes of a {}-byte upload",
                                       ack.durable_bytes, begin.total_bytes));
  }
  result.resumed_from_bytes = ack.durable_bytes;
  uint64_t durable = ack.durable_bytes;
  uint64_t next = durable;         // First byte not yet sent.
  std::deque<uint64_t> in_flight;  // End offsets of the chunks awaiting their ACK, in order.
  if (progress) progress(durable, begin.total_bytes);
  while (durable < begin.total_bytes) {
    while (next < begin.total_bytes && in_flight.size() < size_t(options.window_chunks)) {
      const uint64_t n = std::min<uint64_t>(begin.chunk_size_bytes, begin.total_bytes - next);
      RETURN_IF_ERROR(
          session.Send(UploadChunk{begin.round, next, std::string(blob.substr(next, n))}));
      result.sent_bytes += n;
      next += n;
      in_flight.push_back(next);
      result.sending = std::chrono::steady_clock::now() - start;
    }
    const auto wait_start = std::chrono::steady_clock::now();
    ASSIGN_OR_RETURN(ack, ReceiveAck(session, begin.round));
    if (next < begin.total_bytes) {
      result.window_stall += std::chrono::steady_clock::now() - wait_start;
    }
    if (ack.durable_bytes != in_flight.front()) {
      return BadAck(session, fmt::format("chunk [{}, {}) acknowledged as {} durable bytes", durable,
                                         in_flight.front(), ack.durable_bytes));
    }
    in_flight.pop_front();
    durable = ack.durable_bytes;
    if (progress) progress(durable, begin.total_bytes);
  }
  return result;
}

}  // namespace fedec::proto
