#include "tools/bench_upload/link_pipeline.h"

#include <time.h>

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include "fmt/format.h"
#include "proto_bin/upload.h"

namespace fedec::bench_upload {
namespace {

using SteadyClock = std::chrono::steady_clock;

double Seconds(std::chrono::nanoseconds d) { return std::chrono::duration<double>(d).count(); }

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
}

// One part: connect, upload, and check that it ended as the payload expects.
Status UploadPart(const Payload& payload, const proto::UploadBegin& begin, std::string_view part,
                  const LinkOptions& options, TransferRecord* record) {
  const std::string& robot = begin.robot_id;
  const auto start = SteadyClock::now();
  ASSIGN_OR_RETURN(proto::ClientSession session,
                   payload.server->Connect(robot, options.rate_mbps * 1e6));
  const double connect_s = Seconds(SteadyClock::now() - start);
  proto::UploadResult result;
  StatusOr<proto::UploadResult> done = proto::SendUpload(
      session, begin, part, nullptr, proto::UploadOptions{options.window_chunks, &result});
  record->seconds += Seconds(SteadyClock::now() - start);
  record->sending_seconds += connect_s + Seconds(result.sending);
  record->window_stall_s += Seconds(result.window_stall);
  record->wire_bytes += session.bytes_sent();
  if (payload.refused_at_commit) {
    // The refusal comes after the commit, which needs every byte and the SHA-256.
    if (done.status().code() != StatusCode::kInvalidArgument ||
        result.sent_bytes + options.chunk_bytes < part.size()) {
      return InternalError(
          fmt::format("raw upload as {}: expected a refusal at commit after "
                      "{} bytes, got {} after {} bytes",
                      robot, part.size(), done.status().ToString(), result.sent_bytes));
    }
    record->verdict = "refused at commit: " + std::string(done.status().message());
    return OkStatus();
  }
  RETURN_IF_ERROR(done.status().WithContext(fmt::format("upload as {}", robot)));
  record->verdict = "committed";
  return OkStatus();
}

}  // namespace

Status PlanParts(Payload* payload, const LinkOptions& options) {
  payload->begins.clear();
  for (uint64_t at = 0; at < payload->bytes.size(); at += options.part_bytes) {
    const size_t index = payload->begins.size();
    if (index >= payload->robots.size()) {
      return InvalidArgumentError(fmt::format("{} bytes need more than {} parts of {} bytes",
                                              payload->bytes.size(), payload->robots.size(),
                                              options.part_bytes));
    }
    const std::string_view part = std::string_view(payload->bytes).substr(at, options.part_bytes);
    payload->begins.push_back(proto::MakeUploadBegin(payload->round, payload->robots[index],
                                                     payload->num_samples, payload->embedding, part,
                                                     options.chunk_bytes));
  }
  return OkStatus();
}

StatusOr<TransferRecord> UploadPayload(Payload& payload, const LinkOptions& options) {
  if (payload.begins.empty()) RETURN_IF_ERROR(PlanParts(&payload, options));
  TransferRecord record = payload.record;
  record.bytes = payload.bytes.size() + payload.embedding.size() * sizeof(float);
  record.parts = static_cast<int>(payload.begins.size());
  for (size_t i = 0; i < payload.begins.size(); ++i) {
    const std::string_view part =
        std::string_view(payload.bytes).substr(i * options.part_bytes, options.part_bytes);
    RETURN_IF_ERROR(UploadPart(payload, payload.begins[i], part, options, &record));
  }
  return record;
}

namespace {

// The hand-off between the worker preparing payloads and the link: at most one prepared
// payload waits, so the worker runs one payload ahead of the wire.
class Handoff {
 public:
  // Blocks until the slot is free; false once cancelled.
  bool WaitForRoom() {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return cancelled_ || ready_.empty(); });
    return !cancelled_;
  }
  void Put(StatusOr<Payload> payload) {
    std::lock_guard<std::mutex> lock(mu_);
    ready_.push_back(std::move(payload));
    cv_.notify_all();
  }
  // Blocks until a payload (or its error) is there.
  StatusOr<Payload> Take() {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return !ready_.empty(); });
    StatusOr<Payload> next = std::move(ready_.front());
    ready_.pop_front();
    cv_.notify_all();
    return next;
  }
  void Cancel() {
    std::lock_guard<std::mutex> lock(mu_);
    cancelled_ = true;
    cv_.notify_all();
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<StatusOr<Payload>> ready_;
  bool cancelled_ = false;
};

// Makes a payload and plans its parts (hashing is preparation too), timing the CPU.
StatusOr<Payload> Prepare(const PayloadMaker& make, const LinkOptions& options) {
  const double cpu_start = ThreadCpuSeconds();
  ASSIGN_OR_RETURN(Payload payload, make());
  RETURN_IF_ERROR(PlanParts(&payload, options));
  payload.record.prepare_cpu_s = ThreadCpuSeconds() - cpu_start;
  return payload;
}

}  // namespace

StatusOr<PipelineResult> RunPipeline(const std::vector<PayloadMaker>& makers,
                                     const LinkOptions& options,
                                     const std::function<void(const TransferRecord&)>& on_done) {
  Handoff handoff;
  std::thread worker([&] {
    for (const PayloadMaker& make : makers) {
      if (!handoff.WaitForRoom()) return;
      handoff.Put(Prepare(make, options));
    }
  });
  PipelineResult out;
  Status status;
  for (size_t i = 0; i < makers.size() && status.ok(); ++i) {
    const auto wait_start = SteadyClock::now();
    StatusOr<Payload> next = handoff.Take();
    const double waited = Seconds(SteadyClock::now() - wait_start);
    if (!next.ok()) {
      status = next.status();
      break;
    }
    if (i == 0) out.startup_s = waited;
    StatusOr<TransferRecord> t = UploadPayload(*next, options);
    if (!t.ok()) {
      status = t.status();
      break;
    }
    t->link_wait_s = i == 0 ? 0 : waited;
    if (on_done) on_done(*t);
    out.transfers.push_back(std::move(*t));
  }
  handoff.Cancel();
  worker.join();
  RETURN_IF_ERROR(status);
  return out;
}

}  // namespace fedec::bench_upload
