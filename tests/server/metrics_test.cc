#include "server/metrics.h"

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::server {
namespace {

using ::testing::HasSubstr;

TEST(ServerMetrics, RendersThePrometheusTextFormatByteForByte) {
  ServerMetrics m;
  m.SetOpenRound(3);
  m.ConnectionOpened();
  m.ConnectionOpened();
  m.ConnectionClosed();
  m.AddBytes(1000, 20);
  m.AddBytes(24, 5);
  m.UploadAccepted();
  m.UploadAccepted();
  m.UploadRejected(UploadRejection::kStaleRound);
  m.UploadRejected(UploadRejection::kInvalidUpdate);
  m.UploadRejected(UploadRejection::kInvalidUpdate);
  m.RoundClosed({.aggregated = true,
                 .duration_s = 4.5,
                 .dbscan_s = 0.25,
                 .aggregation_s = 1.5,
                 .robots = 2,
                 .clusters = 1});
  m.RoundClosed({.aggregated = true,
                 .duration_s = 40,
                 .dbscan_s = 0.125,
                 .aggregation_s = 2,
                 .robots = 3,
                 .clusters = 2});
  m.RoundClosed({.aggregated = false, .duration_s = 600});
  const std::string golden =
      "# HELP fedec_open_round The round open for uploads.\n"
      "# TYPE fedec_open_round gauge\n"
      "fedec_open_round 3\n"
      "# HELP fedec_robots_connected Authenticated robot connections open now.\n"
      "# TYPE fedec_robots_connected gauge\n"
      "fedec_robots_connected 1\n"
      "# HELP fedec_received_bytes_total Bytes received on authenticated connections, "
      "frames included.\n"
      "# TYPE fedec_received_bytes_total counter\n"
      "fedec_received_bytes_total 1024\n"
      "# HELP fedec_sent_bytes_total Bytes sent on authenticated connections, frames "
      "included.\n"
      "# TYPE fedec_sent_bytes_total counter\n"
      "fedec_sent_bytes_total 25\n"
      "# HELP fedec_uploads_accepted_total Uploads committed durably and counted for their "
      "round.\n"
      "# TYPE fedec_uploads_accepted_total counter\n"
      "fedec_uploads_accepted_total 2\n"
      "# HELP fedec_uploads_rejected_total Uploads refused, by reason.\n"
      "# TYPE fedec_uploads_rejected_total counter\n"
      "fedec_uploads_rejected_total{reason=\"stale_round\"} 1\n"
      "fedec_uploads_rejected_total{reason=\"bad_manifest\"} 0\n"
      "fedec_uploads_rejected_total{reason=\"checksum\"} 0\n"
      "fedec_uploads_rejected_total{reason=\"invalid_update\"} 2\n"
      "fedec_uploads_rejected_total{reason=\"aggregation\"} 0\n"
      "# HELP fedec_rounds_total Rounds closed, by outcome.\n"
      "# TYPE fedec_rounds_total counter\n"
      "fedec_rounds_total{outcome=\"aggregated\"} 2\n"
      "fedec_rounds_total{outcome=\"skipped\"} 1\n"
      "# HELP fedec_round_duration_seconds Aggregated rounds: first accepted upload to "
      "result durable.\n"
      "# TYPE fedec_round_duration_seconds histogram\n"
      "fedec_round_duration_seconds_bucket{le=\"1\"} 0\n"
      "fedec_round_duration_seconds_bucket{le=\"5\"} 1\n"
      "fedec_round_duration_seconds_bucket{le=\"10\"} 1\n"
      "fedec_round_duration_seconds_bucket{le=\"30\"} 1\n"
      "fedec_round_duration_seconds_bucket{le=\"60\"} 2\n"
      "fedec_round_duration_seconds_bucket{le=\"120\"} 2\n"
      "fedec_round_duration_seconds_bucket{le=\"300\"} 2\n"
      "fedec_round_duration_seconds_bucket{le=\"600\"} 2\n"
      "fedec_round_duration_seconds_bucket{le=\"1800\"} 2\n"
      "fedec_round_duration_seconds_bucket{le=\"3600\"} 2\n"
      "fedec_round_duration_seconds_bucket{le=\"+Inf\"} 2\n"
      "fedec_round_duration_seconds_sum 44.5\n"
      "fedec_round_duration_seconds_count 2\n"
      "# HELP fedec_last_round_dbscan_seconds Last aggregated round: validating and "
      "clustering the embeddings.\n"
      "# TYPE fedec_last_round_dbscan_seconds gauge\n"
      "fedec_last_round_dbscan_seconds 0.125\n"
      "# HELP fedec_last_round_aggregation_seconds Last aggregated round: loading, "
      "validating and averaging the models.\n"
      "# TYPE fedec_last_round_aggregation_seconds gauge\n"
      "fedec_last_round_aggregation_seconds 2\n"
      "# HELP fedec_last_round_robots Last aggregated round: uploads it closed with.\n"
      "# TYPE fedec_last_round_robots gauge\n"
      "fedec_last_round_robots 3\n"
      "# HELP fedec_last_round_clusters Last aggregated round: cluster models.\n"
      "# TYPE fedec_last_round_clusters gauge\n"
      "fedec_last_round_clusters 2\n";
  EXPECT_EQ(m.Render(), golden);
}

TEST(ServerMetrics, RoundLongerThanTheLastBucketCountsOnlyInInf) {
  ServerMetrics m;
  m.RoundClosed({.aggregated = true, .duration_s = 7200});
  const std::string text = m.Render();
  EXPECT_THAT(text, HasSubstr("fedec_round_duration_seconds_bucket{le=\"3600\"} 0\n"));
  EXPECT_THAT(text, HasSubstr("fedec_round_duration_seconds_bucket{le=\"+Inf\"} 1\n"));
  EXPECT_THAT(text, HasSubstr("fedec_round_duration_seconds_sum 7200\n"));
}

TEST(ServerMetrics, EveryFamilyHasHelpAndTypeBeforeItsSamples) {
  ServerMetrics m;
  const std::string text = m.Render();
  std::string family;
  size_t pos = 0;
  while (pos < text.size()) {
    const size_t eol = text.find('\n', pos);
    ASSERT_NE(eol, std::string::npos) << "the exposition ends with a newline";
    const std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    if (line.rfind("# HELP ", 0) == 0) {
      family = line.substr(7, line.find(' ', 7) - 7);
      continue;
    }
    if (line.rfind("# TYPE ", 0) == 0) {
      EXPECT_EQ(line.substr(7, family.size()), family);
      continue;
    }
    ASSERT_FALSE(family.empty()) << "sample before any HELP: " << line;
    EXPECT_EQ(line.rfind(family, 0), 0u) << line << " is not of family " << family;
  }
}

}  // namespace
}  // namespace fedec::server
