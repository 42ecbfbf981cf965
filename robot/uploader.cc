#include "robot/uploader.h"

#include <chrono>
#include <variant>

#include "fmt/format.h"
#include "proto_bin/blob_format.h"

namespace fedec::robot {
namespace {

// The next CHUNK_ACK for `round`, skipping heartbeats; errors become statuses.
StatusOr<int64_t> ReceiveAck(proto::ClientSession& session, int64_t round) {
  while (true) {
    ASSIGN_OR_RETURN(proto::Message message, session.Receive());
    if (auto* ack = std::get_if<proto::ChunkAck>(&message)) {
      if (static_cast<int64_t>(ack->round) != round) {
        return UnavailableError(fmt::format("ack for round {} while uploading round {}",
                                            ack->round, round));
      }
      return static_cast<int64_t>(ack->durable_bytes);
    }
    if (auto* error = std::get_if<proto::Error>(&message)) return ServerErrorToStatus(*error);
    if (std::holds_alternative<proto::Heartbeat>(message)) continue;
    return UnavailableError(fmt::format("unexpected {} during an upload",
                                        proto::MessageTypeName(proto::TypeOf(message))));
  }
}

}  // namespace

Status ServerErrorToStatus(const proto::Error& error) {
  std::string text = fmt::format("server: {}: {}", proto::ErrorCodeName(error.code), error.text);
  switch (error.code) {
    case proto::ErrorCode::kStaleRound: return OutOfRangeError(text);
    case proto::ErrorCode::kRejectedUpdate: return InvalidArgumentError(text);
    case proto::ErrorCode::kNotFound: return NotFoundError(text);
    case proto::ErrorCode::kUnauthenticated: return UnauthenticatedError(text);
    case proto::ErrorCode::kVersionUnsupported: return FailedPreconditionError(text);
    default: return UnavailableError(text);
  }
}

StatusOr<UploadReport> Upload(proto::ClientSession& session, const std::string& robot_id,
                              const PendingUpload& upload, uint32_t chunk_bytes,
                              const std::function<void(int64_t)>& on_chunk) {
  const auto start = std::chrono::steady_clock::now();
  const int64_t total = static_cast<int64_t>(upload.blob.size());
  proto::UploadBegin begin;
  begin.round = static_cast<uint64_t>(upload.round);
  begin.robot_id = robot_id;
  begin.num_samples = static_cast<uint64_t>(upload.num_samples);
  begin.embedding = upload.embedding;
  begin.blob_sha256 = proto::Sha256Of(upload.blob);
  begin.total_bytes = static_cast<uint64_t>(total);
  begin.chunk_size_bytes = chunk_bytes;
  RETURN_IF_ERROR(session.Send(begin));
  ASSIGN_OR_RETURN(int64_t durable, ReceiveAck(session, upload.round));
  UploadReport report;
  report.resumed_from = durable;
  while (durable < total) {
    const int64_t n = std::min<int64_t>(chunk_bytes, total - durable);
    proto::UploadChunk chunk{begin.round, static_cast<uint64_t>(durable),
                             upload.blob.substr(static_cast<size_t>(durable),
                                                static_cast<size_t>(n))};
    RETURN_IF_ERROR(session.Send(chunk));
    report.bytes_sent += n;
    ASSIGN_OR_RETURN(int64_t acked, ReceiveAck(session, upload.round));
    if (acked <= durable) {
      return UnavailableError(fmt::format("server acked {} bytes after {} were durable", acked,
                                          durable));
    }
    durable = acked;
    if (on_chunk) on_chunk(durable);
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace fedec::robot
