// ServerMetrics: what fedec-server counts about itself for an operator's scraper (the
// /metrics endpoint, metrics_http.h): rounds by outcome, robots connected, bytes in and
// out, uploads accepted and rejected by reason, round durations, and the DBSCAN and
// aggregation seconds of the last aggregated round. Render() writes them in the
// Prometheus text exposition format, version 0.0.4:
//
//   # HELP <name> <one line of text>
//   # TYPE <name> counter|gauge|histogram
//   <name>{<label>="<value>",...} <value>
//
// one family after another, every family in a fixed order, label values from fixed sets
// (no user input reaches the text, so nothing needs escaping). Counters end in _total.
// The round-duration histogram has cumulative buckets `le` in seconds, +Inf last, then
// _sum and _count. With a store source, the store's group commit (batches, operations,
// largest batch, queueing seconds) and syncs by kind follow, last.
//
// Thread-safety: every method is thread-safe (atomics for the counters, one mutex for the
// round figures); connection threads, the round thread and the metrics thread share one.
#ifndef FEDEC_SERVER_METRICS_H_
#define FEDEC_SERVER_METRICS_H_

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>

namespace fedec::server {

// Why an upload was not counted for a round.
enum class UploadRejection {
  kStaleRound,     // For a round that is not open (a straggler, a replay).
  kBadManifest,    // UPLOAD_BEGIN out of bounds: size, embedding, sample count.
  kChecksum,       // The bytes sent do not hash to the declared sha256.
  kInvalidUpdate,  // Undecodable blob, wrong layout, NaN/Inf, norm or delta bound.
  kAggregation,    // Valid when committed, refused when the round was aggregated.
};
inline constexpr int kNumUploadRejections = 5;
std::string_view UploadRejectionName(UploadRejection reason);

// What a round's closing measured.
struct RoundFigures {
  bool aggregated = true;    // false: skipped at the deadline without a quorum.
  double duration_s = 0;     // First accepted upload to result durable (or skip).
  double dbscan_s = 0;       // Validating embeddings and clustering them.
  double aggregation_s = 0;  // Loading, validating and averaging the cluster models.
  int64_t robots = 0;        // Uploads the round closed with.
  int64_t clusters = 0;
};

// The state store's group commit and syncs so far (group_commit.h, StateStore).
struct StoreFigures {
  uint64_t batches = 0;
  uint64_t batched_operations = 0;
  uint64_t max_batch = 0;
  double queued_s = 0;  // Summed over operations: submit to batch start.
  uint64_t file_syncs = 0;
  uint64_t directory_syncs = 0;
  uint64_t sqlite_commits = 0;
};

class ServerMetrics {
 public:
  // Upper bounds of the round-duration histogram buckets, in seconds.
  static constexpr std::array<double, 10> kRoundBucketsS = {1,   5,   10,  30,   60,
                                                            120, 300, 600, 1800, 3600};

  void ConnectionOpened() { connected_.fetch_add(1, std::memory_order_relaxed); }
  void ConnectionClosed() { connected_.fetch_sub(1, std::memory_order_relaxed); }
  void AddBytes(uint64_t received, uint64_t sent);
  void UploadAccepted() { accepted_.fetch_add(1, std::memory_order_relaxed); }
  void UploadRejected(UploadRejection reason);
  void SetOpenRound(int64_t round) { open_round_.store(round, std::memory_order_relaxed); }
  void RoundClosed(const RoundFigures& figures);

  // When set, Render adds the store's families (fedec_store_*) from it, read at each
  // Render. Set once, before the metrics endpoint serves.
  void SetStoreSource(std::function<StoreFigures()> source) { store_source_ = std::move(source); }

  // The whole exposition, newline-terminated.
  std::string Render() const;

 private:
  std::atomic<int64_t> connected_{0};
  std::atomic<uint64_t> bytes_received_{0};
  std::atomic<uint64_t> bytes_sent_{0};
  std::atomic<uint64_t> accepted_{0};
  std::array<std::atomic<uint64_t>, kNumUploadRejections> rejected_{};
  std::atomic<int64_t> open_round_{0};

  mutable std::mutex mu_;
  uint64_t rounds_aggregated_ = 0;
  uint64_t rounds_skipped_ = 0;
  std::array<uint64_t, kRoundBucketsS.size()> round_buckets_{};  // Not cumulative.
  uint64_t round_count_ = 0;
  double round_sum_s_ = 0;
  RoundFigures last_aggregated_;
  std::function<StoreFigures()> store_source_;
};

}  // namespace fedec::server

#endif  // FEDEC_SERVER_METRICS_H_
