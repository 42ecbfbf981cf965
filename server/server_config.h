// ServerConfig: every setting of fedec-server, with its TOML key, flag, range and
// documentation registered in one table (RegisterServerConfig). deploy/config/
// fedec-server.toml documents the same keys; a test keeps the two in step.
//
// Thread-safety: a plain value; filled once at startup.
#ifndef FEDEC_SERVER_SERVER_CONFIG_H_
#define FEDEC_SERVER_SERVER_CONFIG_H_

#include <cstdint>
#include <string>

#include "common/base/config.h"

namespace fedec::server {

struct ServerConfig {
  std::string listen = "127.0.0.1:7070";
  std::string state_dir = "/var/lib/fedec-server";
  std::string keys = "/etc/fedec/server-keys.toml";
  int expected_robots = 9;
  int min_robots = 2;
  double round_deadline_s = 600;
  // A positive number, or a rule: "silhouette" (fl/eps_silhouette.h), "gap", "auto".
  std::string eps = "silhouette";
  int min_pts = 2;
  // fed_ec: DBSCAN clusters of mean embeddings, one model per cluster (the paper);
  // fedavg: one cluster of every valid robot (no DBSCAN; eps and min_pts unused), the
  // baseline, and a joining robot is handed the global model.
  std::string clustering = "fed_ec";
  std::string model = "wayfast-lite";
  int embedding_dim = 65;  // imagestats; 512 for onnx:resnet18.
  double max_model_l2_norm = 1e5;
  double max_delta_l2_norm = 0;
  double clip_delta_l2_norm = 0;
  std::string aggregation = "mean";  // "mean", "median" or "trimmed_mean".
  double trim_fraction = 0.1;
  int64_t max_num_samples = 1'000'000;
  int max_connections = 4096;
  int max_model_sends = 32;
  int worker_threads = 16;      // The event loop's workers (event_loop.h).
  int aggregation_threads = 2;  // Averaging a round's clusters (fed_ec_round.h).
  std::string metrics_listen = "127.0.0.1:9464";  // Empty: no metrics endpoint.
  double io_timeout_s = 30;
  double handshake_timeout_s = 2;
  std::string log_level = "info";
  // Test-only seams for tests of the real binary (tests/reliability); empty = off.
  std::string test_crash_point;  // "POINT:N": SIGKILL at the N-th POINT (crash_point.h).
  std::string test_wedge_file;   // While this file exists the accept loop stops.
};

// Adds every key of `config` to `schema`, bound to the fields of `config`.
void RegisterServerConfig(base::ConfigSchema& schema, ServerConfig* config);

// Checks the relations between keys that no single range can express.
Status ValidateServerConfig(const ServerConfig& config);

}  // namespace fedec::server

#endif  // FEDEC_SERVER_SERVER_CONFIG_H_
