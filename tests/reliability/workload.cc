#include "tests/reliability/workload.h"

#include <cmath>

#include "common/base/check.h"
#include "common/models/presets.h"
#include "proto_bin/blob_format.h"

namespace fedec::reliability {

tensor::ModelState ValidModel(uint64_t seed) {
  auto model = models::MakeModel("badgr-lite", seed);
  CHECK(model.ok()) << model.status();
  return (*model)->ToModelState();
}

std::string ValidBlob(uint64_t seed) {
  return proto::EncodeBlob(ValidModel(seed), proto::BlobKind::kFull, 0);
}

std::vector<float> TestEmbedding(int robot) {
  return {1.0f + 0.01f * static_cast<float>(robot % 7), 0.5f, 0.25f, 0.125f};
}

tensor::ModelState ModelLerp(const tensor::ModelState& a, const tensor::ModelState& b,
                             float scale) {
  tensor::ModelState out = a;
  for (size_t i = 0; i < out.tensors.size(); ++i) {
    for (size_t j = 0; j < out.tensors[i].values.size(); ++j) {
      out.tensors[i].values[j] += scale * (b.tensors[i].values[j] - a.tensors[i].values[j]);
    }
  }
  return out;
}

double ModelDistance(const tensor::ModelState& a, const tensor::ModelState& b) {
  double sum = 0;
  for (size_t i = 0; i < a.tensors.size(); ++i) {
    for (size_t j = 0; j < a.tensors[i].values.size(); ++j) {
      const double d = a.tensors[i].values[j] - b.tensors[i].values[j];
      sum += d * d;
    }
  }
  return std::sqrt(sum);
}

UploadOutcome UploadVia(const LiveServer& server, const base::HostPort& via, int robot,
                        uint64_t round, const std::string& blob, uint32_t chunk_bytes,
                        proto::SessionOptions options, std::atomic<uint64_t>* last_ack) {
  UploadOutcome out;
  const auto start = std::chrono::steady_clock::now();
  StatusOr<proto::ClientSession> session =
      proto::ClientSession::Connect(via, server.robot(robot), server.key(robot), options);
  if (!session.ok()) {
    out.status = session.status();
    return out;
  }
  proto::UploadBegin begin = proto::MakeUploadBegin(round, server.robot(robot), 100,
                                                    TestEmbedding(robot), blob, chunk_bytes);
  proto::UploadProgressFn progress = nullptr;
  if (last_ack != nullptr) {
    progress = [last_ack](uint64_t durable, uint64_t) { *last_ack = durable; };
  }
  StatusOr<proto::UploadResult> result = proto::SendUpload(*session, begin, blob, progress);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.status = result.status();
  if (result.ok()) out.result = *result;
  return out;
}

UploadOutcome UploadAs(const LiveServer& server, int robot, uint64_t round,
                       const std::string& blob, uint32_t chunk_bytes, double rate_bits_per_s,
                       std::atomic<uint64_t>* last_ack) {
  proto::SessionOptions options;
  options.send_rate_bits_per_s = rate_bits_per_s;
  return UploadVia(server, server.address(), robot, round, blob, chunk_bytes, options, last_ack);
}

StatusOr<uint64_t> ResumeOffset(const LiveServer& server, int robot, uint64_t round,
                                const std::string& blob, uint32_t chunk_bytes) {
  ASSIGN_OR_RETURN(proto::ClientSession session, server.Connect(robot));
  RETURN_IF_ERROR(session.Send(proto::MakeUploadBegin(round, server.robot(robot), 100,
                                                      TestEmbedding(robot), blob, chunk_bytes)));
  ASSIGN_OR_RETURN(proto::Message reply, session.Receive());
  if (auto* ack = std::get_if<proto::ChunkAck>(&reply)) return ack->durable_bytes;
  if (auto* e = std::get_if<proto::Error>(&reply)) {
    return proto::ErrorCodeToStatus(e->code, e->text);
  }
  return InternalError("UPLOAD_BEGIN answered with neither CHUNK_ACK nor ERROR");
}

StatusOr<proto::Message> UploadWhole(const LiveServer& s, int robot, const std::string& blob,
                                uint64_t num_samples) {
  ASSIGN_OR_RETURN(proto::ClientSession c, s.Connect(robot));
  proto::UploadBegin begin =
      proto::MakeUploadBegin(1, s.robot(robot), num_samples, TestEmbedding(robot), blob);
  RETURN_IF_ERROR(c.Send(begin));
  ASSIGN_OR_RETURN(proto::Message reply, c.Receive());
  for (uint64_t off = 0; off < blob.size() && std::holds_alternative<proto::ChunkAck>(reply);
       off += proto::kDefaultChunkBytes) {
    RETURN_IF_ERROR(c.Send(proto::UploadChunk{1, off, blob.substr(off, proto::kDefaultChunkBytes)}));
    ASSIGN_OR_RETURN(reply, c.Receive());
  }
  return reply;
}

StatusOr<std::vector<double>> GoodputMeter::Measure(int uploads, double rate_bits_per_s) {
  std::vector<double> seconds;
  for (int i = 0; i < uploads; ++i) {
    UploadOutcome o = UploadAs(server_, next_robot_++, 1, blob_, 64 * 1024, rate_bits_per_s);
    RETURN_IF_ERROR(o.status.WithContext("goodput upload"));
    seconds.push_back(o.seconds);
  }
  return seconds;
}

}  // namespace fedec::reliability
