// SimulatedFleet: N robots in one process for `fedec bench fleet`, each with its own
// key, TCP connection and authenticated session, its own mean embedding (robots are
// grouped into a few synthetic environments, so that DBSCAN finds clusters) and its own
// update. No training: a robot's local model is the model it holds (the cluster model it
// last received, or the preset's initial weights) plus a small per-robot, per-round
// perturbation, encoded by the robot's real encoder (robot/update_encoder.h: deltas
// against the cluster model once it has one) and uploaded with proto::SendUpload.
//
// A round runs in two phases, like a fleet whose robots all train for about as long:
//   upload  a pool of `workers` threads takes the robots in turn: connect (first round),
//           upload, then MODEL_REQUEST, leaving the session waiting;
//   models  every waiting session is watched with epoll (one-shot); the pool reads the
//           ones with input: heartbeats while the round is open, then the cluster model.
// The client holds one decoded model per cluster (what the robots' deltas are against),
// not one per robot.
//
// Encoding an update (int8 quantisation and deflate at level 6) is work each real robot
// does on its own computer before it uploads; here every robot shares the server's cores.
// So, by default, before a round's timed phases the fleet encodes `update_variants`
// distinct updates per model the robots hold (one per cluster, plus the initial model),
// and robot i uploads variant i mod update_variants of its model's: every upload still
// has its own session, encryption, SHA-256 and bytes on the wire, and the server does all
// of its work per upload. update_variants 0 encodes each robot's own update inside the
// upload phase instead (the clients' encoding then counts in the round time).
//
// Thread-safety: not thread-safe; RunRound and Join from one thread (they run the pool).
#ifndef FEDEC_TOOLS_BENCH_FLEET_FLEET_SIM_H_
#define FEDEC_TOOLS_BENCH_FLEET_FLEET_SIM_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "common/base/net_address.h"
#include "common/base/statusor.h"
#include "common/tensor/model_state.h"
#include "proto_bin/key_files.h"
#include "proto_bin/session.h"

namespace fedec::bench {

struct FleetOptions {
  int robots = 100;
  int environments = 4;
  std::string model = "badgr-lite";
  std::string codec = "int8";  // robot/update_encoder.h codecs.
  double rate_mbps = 0;        // Each robot's uplink; 0 = unthrottled loopback.
  int workers = 32;
  int embedding_dim = 65;         // imagestats.
  double embedding_sigma = 0.02;  // Spread of a robot's embedding around its environment's.
  double update_sigma = 1e-3;     // Amplitude of the per-robot perturbation of each weight.
  int update_variants = 16;       // Updates encoded per held model before a round; 0: each own.
  uint64_t seed = 1;
  std::chrono::milliseconds io_timeout{600000};
  std::chrono::milliseconds models_timeout{900000};  // The models phase of one round.
};

struct RoundReport {
  int64_t round = 0;
  double encode_s = 0;        // Encoding the variants, before the timed phases (0: none).
  double seconds = 0;         // First upload starts to last model received.
  double upload_phase_s = 0;  // Until every robot's upload is acknowledged.
  double models_phase_s = 0;  // From then until the last model arrived.
  int uploads_ok = 0;
  int failures = 0;                 // Robots whose upload or model failed (message in errors).
  int clustered = 0;                // Robots that received a cluster model (the rest: noise).
  int clusters = 0;                 // Distinct cluster ids received.
  int delta_uploads = 0;            // Uploads that were deltas against a cluster model.
  uint64_t upload_bytes = 0;        // Sum of the blobs' sizes.
  std::vector<std::string> errors;  // The first few.
};

struct JoinReport {
  double seconds = 0;  // Connect + handshake + JOIN until the MODEL arrived.
  int32_t cluster_id = 0;
  uint64_t model_bytes = 0;
};

class SimulatedFleet {
 public:
  // Makes the robots (ids fleet-00000..., keys, embeddings) and one more, `joiner`, that
  // only ever joins; adds all their keys to `keys`.
  static StatusOr<std::unique_ptr<SimulatedFleet>> Create(const FleetOptions& options,
                                                          proto::ServerKeys* keys);
  ~SimulatedFleet();

  // Runs round `round` (1, 2, ... in order) against `server`. `progress` gets lines.
  StatusOr<RoundReport> RunRound(int64_t round, const base::HostPort& server,
                                 const std::function<void(const std::string&)>& progress);
  // A new robot near environment 0 joins (after at least one aggregated round).
  StatusOr<JoinReport> Join(const base::HostPort& server);

  int64_t model_params() const { return initial_.TotalElements(); }

 private:
  struct Robot;
  explicit SimulatedFleet(FleetOptions options);
  Status Upload(Robot& robot, int64_t round, const base::HostPort& server, RoundReport* report);
  // One update from the model `holder` holds, perturbed by `seed` (its round's "training").
  StatusOr<std::string> EncodeUpdateFrom(const Robot& holder, int64_t round, uint64_t seed);
  // Encodes update_variants updates for every model some robot holds, into variants_.
  Status EncodeVariants(int64_t round);
  // The models phase: epoll over the waiting sessions, read by the pool.
  Status CollectModels(int64_t round, RoundReport* report);
  // Handles one readable waiting robot; true when it is done for the round.
  bool OnReadable(Robot& robot, int64_t round, RoundReport* report);
  // The decoded cluster model, decoding (once) from `blob` when it is new.
  StatusOr<std::shared_ptr<const tensor::ModelState>> ClusterModel(int64_t round, int32_t cluster,
                                                                   const std::string* blob);
  std::vector<float> EmbeddingNear(int environment, uint64_t seed) const;
  proto::SessionOptions SessionOptionsFor() const;

  FleetOptions options_;
  tensor::ModelState initial_;
  std::vector<std::vector<float>> centres_;
  std::vector<std::unique_ptr<Robot>> robots_;
  proto::Psk joiner_key_{};
  std::mutex mu_;  // Guards models_ and the report while the pool runs.
  std::map<std::pair<int64_t, int32_t>, std::shared_ptr<const tensor::ModelState>> models_;
  // This round's encoded updates by (model round, cluster) of the model they start from;
  // written by EncodeVariants before the upload phase, read-only during it.
  std::map<std::pair<int64_t, int32_t>, std::vector<std::string>> variants_;
};

}  // namespace fedec::bench

#endif  // FEDEC_TOOLS_BENCH_FLEET_FLEET_SIM_H_
