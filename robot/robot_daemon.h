// RobotDaemon: fedec-robot's process (paper Algorithm 2, for real): each round it
//   1. asks the server which round is open (and picks up a model it missed),
//   2. reopens its dataset folder (samples added meanwhile join: continual adaptation)
//      and trains local_epochs from the model it holds,
//   3. computes the mean embedding of its images,
//   4. encodes its update (codec, delta against its last cluster model, top-k residual)
//      and saves it as pending before the first byte goes out,
//   5. uploads it (throttled, chunked, resuming after a broken connection),
//   6. waits for the round's result: its cluster model, installed, or NOISE (keep its
//      own), and evaluates the model on its validation split.
// With the server unreachable it trains on locally and retries with capped backoff; a
// refused update is retried after a longer backoff of its own (retry_policy.h).
// `--join` runs the new-robot path: embedding only, install the cluster model, stop.
//
// Thread-safety: Run on one thread; the daemon has no others.
#ifndef FEDEC_ROBOT_ROBOT_DAEMON_H_
#define FEDEC_ROBOT_ROBOT_DAEMON_H_

#include <memory>
#include <optional>

#include "common/base/clock.h"
#include "common/base/log.h"
#include "common/base/service_notifier.h"
#include "common/data/dataset.h"
#include "common/embed/embedder.h"
#include "common/models/model.h"
#include "common/models/presets.h"
#include "proto_bin/key_files.h"
#include "proto_bin/session.h"
#include "robot/robot_config.h"
#include "robot/retry_policy.h"
#include "robot/robot_state.h"

namespace fedec::robot {

class RobotDaemon {
 public:
  // Loads the key, the state directory and the initial or saved model.
  static StatusOr<std::unique_ptr<RobotDaemon>> Start(const RobotConfig& config,
                                                      base::Clock* clock);
  // Runs rounds until `rounds` are done (0 = forever) or shutdown; OK on a clean stop.
  Status Run(base::ServiceNotifier* notifier);

 private:
  RobotDaemon(RobotConfig config, base::Clock* clock);
  Status RunJoin();
  Status RunRound();
  StatusOr<proto::ClientSession> Connect();
  // Connects, retrying with backoff; trains one local epoch between failed attempts.
  StatusOr<proto::ClientSession> ConnectPatiently();
  StatusOr<proto::ModelMsg> RequestModel(proto::ClientSession& session, int64_t have_round);
  Status Install(const proto::ModelMsg& msg, bool participated);
  Status PrepareUpload();
  Status UploadPending();
  StatusOr<std::unique_ptr<data::Dataset>> OpenData() const;
  // Trains on the training split; returns its size (the sample count the update carries).
  StatusOr<int64_t> TrainLocally(const data::Dataset& dataset, int epochs);
  // An ERROR frame from the server, as proto::ErrorCodeToStatus maps it.
  static Status ServerError(const proto::Error& error);
  void EvaluateAndLog(const std::string& what);
  // Waits `delay` (RetryPolicy's Pause), pinging the watchdog; early on shutdown.
  void Wait(std::chrono::nanoseconds delay);
  Status Save();

  RobotConfig config_;
  base::Clock* clock_;
  base::Logger log_;
  base::ServiceNotifier* notifier_ = nullptr;
  proto::RobotKey key_;
  models::PresetInfo preset_;
  std::unique_ptr<models::Model> model_;
  std::unique_ptr<embed::Embedder> embedder_;
  RobotState state_;
  RetryPolicy retry_;
};

}  // namespace fedec::robot

#endif  // FEDEC_ROBOT_ROBOT_DAEMON_H_
