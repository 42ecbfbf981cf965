#include "tools/bench_upload/setup_round.h"

#include <variant>

#include "fmt/format.h"
#include "proto_bin/blob_format.h"
#include "proto_bin/upload.h"

namespace fedec::bench_upload {
namespace {

// MODEL_REQUEST{0} until the server answers with the model of round 1 (heartbeats while
// the round is still open).
StatusOr<proto::ModelMsg> RequestRoundOneModel(proto::ClientSession& session,
                                               const std::string& robot) {
  RETURN_IF_ERROR(session.Send(proto::ModelRequest{0}));
  while (true) {
    ASSIGN_OR_RETURN(proto::Message m, session.Receive());
    if (std::holds_alternative<proto::Heartbeat>(m)) continue;
    if (auto* e = std::get_if<proto::Error>(&m)) {
      return proto::ErrorCodeToStatus(e->code,
                                      fmt::format("round-1 model for {}: {}", robot, e->text));
    }
    auto* model = std::get_if<proto::ModelMsg>(&m);
    if (model == nullptr || model->round != 1 || model->cluster_id == proto::kNoiseCluster) {
      return FailedPreconditionError(
          fmt::format("round-1 setup: {} got no cluster model of round 1 (a {} of round {})", robot,
                      proto::MessageTypeName(proto::TypeOf(m)), model ? model->round : 0));
    }
    return std::move(*model);
  }
}

}  // namespace

StatusOr<tensor::ModelState> RunSetupRound(const BenchServer& server,
                                           const std::vector<std::string>& robots,
                                           const tensor::ModelState& initial,
                                           const std::vector<float>& embedding,
                                           uint64_t num_samples) {
  const std::string blob = proto::EncodeBlob(initial, proto::BlobKind::kFull, 0);
  for (const std::string& robot : robots) {
    ASSIGN_OR_RETURN(proto::ClientSession session, server.Connect(robot, 0));
    const proto::UploadBegin begin =
        proto::MakeUploadBegin(1, robot, num_samples, embedding, blob);
    RETURN_IF_ERROR(proto::SendUpload(session, begin, blob).status().WithContext(
        fmt::format("round-1 setup upload as {}", robot)));
  }
  // A new connection each: a session left idle through the other uploads would pass the
  // server's read deadline.
  std::string first_blob;
  for (size_t i = 0; i < robots.size(); ++i) {
    ASSIGN_OR_RETURN(proto::ClientSession session, server.Connect(robots[i], 0));
    ASSIGN_OR_RETURN(proto::ModelMsg model, RequestRoundOneModel(session, robots[i]));
    if (i == 0) {
      first_blob = std::move(model.blob);
    } else if (model.blob != first_blob) {
      return FailedPreconditionError(fmt::format(
          "round-1 setup: {} got another cluster model than {}", robots[i], robots[0]));
    }
  }
  ASSIGN_OR_RETURN(proto::Blob decoded, proto::DecodeBlob(first_blob));
  return std::move(decoded.state);
}

}  // namespace fedec::bench_upload
