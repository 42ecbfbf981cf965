// RobotState: what a robot keeps in its state directory so that a restart continues
// where it stopped (DESIGN.md §8):
//   model.blob     the robot's current model (full, fp32)
//   base.blob      the last cluster model it received: what its deltas are taken against
//   residual.blob  top-k error feedback (what earlier updates did not send)
//   pending.blob   the encoded update awaiting the server's final ACK, with
//   state.json     {"last_closed_round", "base_round", "rounds_done",
//                   "pending": {"round", "num_samples", "embedding"} or null}
// Every file is written with base::WriteFileAtomically, and state.json last, so a crash
// leaves the previous consistent state (a pending blob without its record is ignored).
//
// Thread-safety: not thread-safe; the robot daemon's loop owns it.
#ifndef FEDEC_ROBOT_ROBOT_STATE_H_
#define FEDEC_ROBOT_ROBOT_STATE_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/tensor/model_state.h"

namespace fedec::robot {

struct PendingUpload {
  int64_t round = 0;
  int64_t num_samples = 0;
  std::vector<float> embedding;
  std::string blob;  // The encoded update, as it goes on the wire.
};

struct RobotState {
  int64_t last_closed_round = 0;  // The newest round the robot knows has closed.
  int64_t base_round = 0;         // Round of base (0: none; uploads go out full).
  int64_t rounds_done = 0;
  std::optional<tensor::ModelState> model;
  std::optional<tensor::ModelState> base;
  std::optional<tensor::ModelState> residual;
  std::optional<PendingUpload> pending;
};

// Loads the state in `dir` (an empty state when the directory holds none). Errors name
// the file that is unreadable or corrupt.
StatusOr<RobotState> LoadRobotState(const std::string& dir);

// Writes every part of `state` durably (see the header comment for the order).
Status SaveRobotState(const std::string& dir, const RobotState& state);

}  // namespace fedec::robot

#endif  // FEDEC_ROBOT_ROBOT_STATE_H_
