#include "server/server_config.h"

#include <charconv>
#include <cmath>
#include <cstdlib>

#include "common/base/net_address.h"
#include "fmt/format.h"
#include "server/crash_point.h"

namespace fedec::server {
namespace {

Status ValidateEps(std::string_view text) {
  if (text == "auto" || text == "gap" || text == "silhouette") return OkStatus();
  std::string s(text);
  char* end = nullptr;
  double eps = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(eps) || eps <= 0) {
    return InvalidArgumentError("expected a positive number, \"auto\", \"gap\" or \"silhouette\"");
  }
  return OkStatus();
}

Status ValidateMetricsListen(std::string_view text) {
  if (text.empty()) return OkStatus();
  return base::ValidateHostPort(text);
}

// The server's fixed thread counts (event_loop.h, fed_ec_round.h).
void RegisterThreadKeys(base::ConfigSchema& schema, ServerConfig* c) {
  schema
      .Int("worker_threads", &c->worker_threads, 1, 256,
           "threads that decode, validate and durably store robots' messages for the one "
           "event loop that holds every connection; also how many uploads' steps can share "
           "one group commit; the server's thread count does not grow with the fleet")
      .Int("aggregation_threads", &c->aggregation_threads, 1, 256,
           "threads averaging a round's cluster models (over clusters and tensor slices); "
           "a given count always gives the same bits");
}

Status ValidateCrashPoint(std::string_view text) { return ParseCrashPoint(text).status(); }

// The test-only keys (crash_point.h, server_daemon.h), kept apart from the daemon's own.
void RegisterTestSeams(base::ConfigSchema& schema, ServerConfig* c) {
  schema
      .String("test_crash_point", &c->test_crash_point,
              "TEST ONLY (tests/reliability): POINT:N makes the server SIGKILL itself the N-th "
              "time its state store reaches POINT (chunk_written, chunk_synced, "
              "upload_renamed, generation_blob_written, generation_blobs_done); empty = off",
              ValidateCrashPoint)
      .String("test_wedge_file", &c->test_wedge_file,
              "TEST ONLY (tests/reliability): while this file exists the accept loop stops, "
              "neither accepting nor pinging the watchdog, as a deadlocked loop would; "
              "empty = off");
}

// How robots are grouped: DBSCAN's eps rule and minPts, or one FedAvg cluster.
void RegisterClusteringKeys(base::ConfigSchema& schema, ServerConfig* c) {
  schema
      .String("eps", &c->eps,
              "DBSCAN radius on mean embeddings: a positive number, or chosen each round by "
              "\"silhouette\" (the linkage cut of the highest mean silhouette, "
              "fl/eps_silhouette.h), \"gap\" (the largest jump in the robots' linkage "
              "distances, fl/eps_gap.h) or \"auto\" (the knee of the k-distance curve)",
              ValidateEps)
      .Int("min_pts", &c->min_pts, 1, 1000,
           "DBSCAN minPts: robots within eps (itself included) that make a core point")
      .Choice("clustering", &c->clustering, {"fed_ec", "fedavg"},
              "fed_ec: one model per DBSCAN cluster of mean embeddings (the paper); fedavg: "
              "one global model of every robot (eps and min_pts unused), joiners get it");
}

}  // namespace

void RegisterServerConfig(base::ConfigSchema& schema, ServerConfig* c) {
  RegisterThreadKeys(schema, c);
  schema
      .String("listen", &c->listen, "address and port to accept robots on (HOST:PORT)",
              base::ValidateHostPort)
      .String("state_dir", &c->state_dir,
              "directory for the durable state: uploads, cluster models, metadata")
      .String("keys", &c->keys, "TOML file of robot ids and their pre-shared keys")
      .Int("expected_robots", &c->expected_robots, 1, 100000,
           "robots in the fleet; a round closes early once all of them have uploaded")
      .Int("min_robots", &c->min_robots, 1, 100000,
           "quorum: uploads a round needs to be aggregated at its deadline")
      .Double("round_deadline_s", &c->round_deadline_s, 1, 7 * 86400,
              "seconds after its opening at which a round closes with the uploads it has");
  RegisterClusteringKeys(schema, c);
  schema
      .Choice("model", &c->model, {"wayfast", "wayfast-lite", "badgr", "badgr-lite"},
              "model preset every robot trains; uploads of another layout are refused")
      .Int("embedding_dim", &c->embedding_dim, 1, 512,
           "length of the robots' mean embeddings (65 for imagestats, 512 for onnx:resnet18)")
      .Double("max_model_l2_norm", &c->max_model_l2_norm, 0, 1e12,
              "an uploaded model whose L2 norm exceeds this is refused; 0 = no bound")
      .Double("max_delta_l2_norm", &c->max_delta_l2_norm, 0, 1e12,
              "a delta update whose L2 norm exceeds this is refused; 0 = no bound")
      .Double("clip_delta_l2_norm", &c->clip_delta_l2_norm, 0, 1e12,
              "each update's step is clipped to this L2 norm before averaging; 0 = off")
      .Choice("aggregation", &c->aggregation, {"mean", "median", "trimmed_mean"},
              "rule that makes a cluster's model: the sample-weighted mean (streamed, 2x model "
              "size of memory), or the unweighted coordinate-wise median or trimmed mean, "
              "robust to a few poisoned robots but holding every model of the cluster at once "
              "(cluster size x model size)")
      .Double("trim_fraction", &c->trim_fraction, 0, 0.49,
              "trimmed_mean: fraction of each coordinate's values cut at each end; nothing is "
              "cut in clusters of fewer than 1 / trim_fraction robots")
      .Int("max_num_samples", &c->max_num_samples, 1, 1'000'000'000,
           "largest sample count a robot may claim (it weights the average)")
      .Int("max_connections", &c->max_connections, 1, 1'000'000,
           "connections served at once; more are closed on arrival")
      .Int("max_model_sends", &c->max_model_sends, 1, 100000,
           "cluster models being sent at once (each holds about three copies of the model in "
           "memory); other robots wait their turn, heartbeats keeping them connected")
      .String("metrics_listen", &c->metrics_listen,
              "address (HOST:PORT) of the Prometheus /metrics endpoint; keep it on loopback "
              "or a management network; empty disables it",
              ValidateMetricsListen)
      .Double("io_timeout_s", &c->io_timeout_s, 0.1, 3600,
              "a connection silent for this long is closed")
      .Double("handshake_timeout_s", &c->handshake_timeout_s, 0.1, 60,
              "seconds an unauthenticated connection may take to authenticate")
      .Choice("log_level", &c->log_level, {"debug", "info", "warning", "error"},
              "least severe log level printed");
  RegisterTestSeams(schema, c);
}

Status ValidateServerConfig(const ServerConfig& c) {
  if (c.min_robots > c.expected_robots) {
    return InvalidArgumentError(fmt::format(
        "min_robots = {} exceeds expected_robots = {}", c.min_robots, c.expected_robots));
  }
  return OkStatus();
}

}  // namespace fedec::server
