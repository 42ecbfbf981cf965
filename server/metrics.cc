#include "server/metrics.h"

#include "common/base/check.h"
#include "fmt/format.h"

namespace fedec::server {
namespace {

void Family(std::string& out, std::string_view name, std::string_view type, std::string_view help) {
  out += fmt::format("# HELP {} {}\n# TYPE {} {}\n", name, help, name, type);
}

// A family of one unlabelled sample.
template <class T>
void Scalar(std::string& out, std::string_view name, std::string_view type, std::string_view help,
            const T& value) {
  Family(out, name, type, help);
  out += fmt::format("{} {}\n", name, value);
}

}  // namespace

std::string_view UploadRejectionName(UploadRejection reason) {
  switch (reason) {
    case UploadRejection::kStaleRound:
      return "stale_round";
    case UploadRejection::kBadManifest:
      return "bad_manifest";
    case UploadRejection::kChecksum:
      return "checksum";
    case UploadRejection::kInvalidUpdate:
      return "invalid_update";
    case UploadRejection::kAggregation:
      return "aggregation";
  }
  CHECK(false) << "unknown UploadRejection " << static_cast<int>(reason);
  return "";
}

void ServerMetrics::AddBytes(uint64_t received, uint64_t sent) {
  bytes_received_.fetch_add(received, std::memory_order_relaxed);
  bytes_sent_.fetch_add(sent, std::memory_order_relaxed);
}

void ServerMetrics::UploadRejected(UploadRejection reason) {
  const int i = static_cast<int>(reason);
  CHECK(i >= 0 && i < kNumUploadRejections) << "UploadRejection " << i;
  rejected_[i].fetch_add(1, std::memory_order_relaxed);
}

void ServerMetrics::RoundClosed(const RoundFigures& figures) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!figures.aggregated) {
    ++rounds_skipped_;
    return;
  }
  ++rounds_aggregated_;
  for (size_t b = 0; b < kRoundBucketsS.size(); ++b) {
    if (figures.duration_s <= kRoundBucketsS[b]) {
      ++round_buckets_[b];
      break;
    }
  }
  ++round_count_;
  round_sum_s_ += figures.duration_s;
  last_aggregated_ = figures;
}

namespace {

void RenderStore(std::string& out, const StoreFigures& f) {
  Scalar(out, "fedec_store_batches_total", "counter",
         "Group-commit batches run by the store.", f.batches);
  Scalar(out, "fedec_store_batched_operations_total", "counter",
         "Upload steps (begin, chunk, commit) run in group-commit batches.",
         f.batched_operations);
  Scalar(out, "fedec_store_batch_max_operations", "gauge",
         "The largest group-commit batch.", f.max_batch);
  Scalar(out, "fedec_store_queued_seconds_total", "counter",
         "Seconds upload steps waited for their batch to start, summed.", f.queued_s);
  Family(out, "fedec_store_syncs_total", "counter",
         "Syncs of the state store, by kind (a SQLite commit is one WAL fsync).");
  out += fmt::format("fedec_store_syncs_total{{kind=\"file\"}} {}\n", f.file_syncs);
  out += fmt::format("fedec_store_syncs_total{{kind=\"directory\"}} {}\n", f.directory_syncs);
  out += fmt::format("fedec_store_syncs_total{{kind=\"sqlite_commit\"}} {}\n", f.sqlite_commits);
}

}  // namespace

std::string ServerMetrics::Render() const {
  std::string out;
  Scalar(out, "fedec_open_round", "gauge", "The round open for uploads.", open_round_.load());
  Scalar(out, "fedec_robots_connected", "gauge",
         "Authenticated robot connections open now.", connected_.load());
  Scalar(out, "fedec_received_bytes_total", "counter",
         "Bytes received on authenticated connections, frames included.", bytes_received_.load());
  Scalar(out, "fedec_sent_bytes_total", "counter",
         "Bytes sent on authenticated connections, frames included.", bytes_sent_.load());
  Scalar(out, "fedec_uploads_accepted_total", "counter",
         "Uploads committed durably and counted for their round.", accepted_.load());
  Family(out, "fedec_uploads_rejected_total", "counter", "Uploads refused, by reason.");
  for (int i = 0; i < kNumUploadRejections; ++i) {
    out += fmt::format("fedec_uploads_rejected_total{{reason=\"{}\"}} {}\n",
                       UploadRejectionName(static_cast<UploadRejection>(i)), rejected_[i].load());
  }
  std::lock_guard<std::mutex> lock(mu_);
  Family(out, "fedec_rounds_total", "counter", "Rounds closed, by outcome.");
  out += fmt::format("fedec_rounds_total{{outcome=\"aggregated\"}} {}\n", rounds_aggregated_);
  out += fmt::format("fedec_rounds_total{{outcome=\"skipped\"}} {}\n", rounds_skipped_);
  Family(out, "fedec_round_duration_seconds", "histogram",
         "Aggregated rounds: first accepted upload to result durable.");
  uint64_t cumulative = 0;
  for (size_t b = 0; b < kRoundBucketsS.size(); ++b) {
    cumulative += round_buckets_[b];
    out += fmt::format("fedec_round_duration_seconds_bucket{{le=\"{}\"}} {}\n", kRoundBucketsS[b],
                       cumulative);
  }
  out += fmt::format("fedec_round_duration_seconds_bucket{{le=\"+Inf\"}} {}\n", round_count_);
  out += fmt::format("fedec_round_duration_seconds_sum {}\n", round_sum_s_);
  out += fmt::format("fedec_round_duration_seconds_count {}\n", round_count_);
  Scalar(out, "fedec_last_round_dbscan_seconds", "gauge",
         "Last aggregated round: validating and clustering the embeddings.",
         last_aggregated_.dbscan_s);
  Scalar(out, "fedec_last_round_aggregation_seconds", "gauge",
         "Last aggregated round: loading, validating and averaging the models.",
         last_aggregated_.aggregation_s);
  Scalar(out, "fedec_last_round_robots", "gauge",
         "Last aggregated round: uploads it closed with.", last_aggregated_.robots);
  Scalar(out, "fedec_last_round_clusters", "gauge",
         "Last aggregated round: cluster models.", last_aggregated_.clusters);
  if (store_source_) RenderStore(out, store_source_());
  return out;
}

}  // namespace fedec::server
