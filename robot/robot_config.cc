#include "robot/robot_config.h"

#include "common/base/net_address.h"
#include "fmt/format.h"

namespace fedec::robot {
namespace {

// Robot ids appear in file names, logs and metrics: keep them to a safe alphabet.
Status ValidateRobotId(std::string_view id) {
  if (id.empty() || id.size() > 64) return InvalidArgumentError("expected 1 to 64 characters");
  for (char c : id) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '-' || c == '_' || c == '.';
    if (!ok) {
      return InvalidArgumentError(
          fmt::format("character '{}' is not allowed (use A-Z a-z 0-9 - _ .)", c));
    }
  }
  return OkStatus();
}

Status ValidateEmbedder(std::string_view spec) {
  if (spec == "imagestats") return OkStatus();
  if (spec.starts_with("onnx:") && spec.size() > 5) return OkStatus();
  return InvalidArgumentError("expected imagestats or onnx:PATH");
}

}  // namespace

void RegisterRobotConfig(base::ConfigSchema& schema, RobotConfig* c) {
  schema.String("id", &c->id, "this robot's name, as in the server's key file",
                ValidateRobotId)
      .String("key_file", &c->key_file, "this robot's key file, written by `fedec keygen`")
      .String("server", &c->server, "the fedec-server to federate with (HOST:PORT)",
              base::ValidateHostPort)
      .String("data", &c->data,
              "dataset folder (WayFAST format); samples added while running join the "
              "next round")
      .String("state_dir", &c->state_dir,
              "directory for the model, the last received model and unacknowledged "
              "updates")
      .Choice("model", &c->model, {"wayfast", "wayfast-lite", "badgr", "badgr-lite"},
              "model preset to train; must match the server's")
      .String("embedder", &c->embedder,
              "fixed image embedder for the mean embedding: imagestats or onnx:PATH",
              ValidateEmbedder)
      .Int("local_epochs", &c->local_epochs, 1, 1000, "epochs of local training per round")
      .Int("batch", &c->batch, 1, 4096, "training batch size")
      .Int("rounds", &c->rounds, 0, 1000000, "stop after this many rounds; 0 = run forever")
      .Double("upload_mbps", &c->upload_mbps, 0.001, 100000,
              "uplink throttle in Mbit/s (12 emulates the paper's link)")
      .Choice("codec", &c->codec, {"fp32", "fp16", "int8", "topk", "topk8"},
              "update codec on the wire (topk8: top-k with int8 values)")
      .Bool("join", &c->join,
            "new robot: send the embedding only and install the cluster model, no training")
      .Int("init_seed", &c->init_seed, 0, 1 << 30,
           "seed of the initial model; every robot of a fleet must use the same one")
      .Double("learning_rate", &c->learning_rate, 1e-7, 1, "Adam learning rate")
      .Double("val_fraction", &c->val_fraction, 0.01, 0.9,
              "share of the local data held out to evaluate models on")
      .Int("chunk_kib", &c->chunk_kib, 4, 4096,
           "upload chunk size; a broken connection re-sends at most one chunk")
      .Double("topk_density", &c->topk_density, 1e-4, 1,
              "share of each tensor's entries the topk and topk8 codecs send")
      .Double("io_timeout_s", &c->io_timeout_s, 1, 3600,
              "a connection silent for this long is given up and retried")
      .Double("refused_retry_initial_s", &c->refused_retry_initial_s, 0.1, 600,
              "first wait after the server refuses an update, doubling (jittered) up to 10 "
              "min; lower it only in tests")
      .Choice("log_level", &c->log_level, {"debug", "info", "warning", "error"},
              "least severe log level printed");
}

}  // namespace fedec::robot
