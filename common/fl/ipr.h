// The incentivized participation rate (IPR, Cho et al. 2022; paper eq. in Sec. IV):
//   IPR = (1/M) sum_r 1[ FL model beats robot r's local model on r's validation data ],
// the share of robots that gain from taking part. With validation losses (lower is
// better), robot r counts when fl_loss < local_loss; a tie or a NaN counts as no gain.
//
// Thread-safety: a pure function.
#ifndef FEDEC_COMMON_FL_IPR_H_
#define FEDEC_COMMON_FL_IPR_H_

#include <span>

#include "common/base/statusor.h"

namespace fedec::fl {

struct RobotLosses {
  double fl_loss = 0;     // Validation loss of the FL model the robot received.
  double local_loss = 0;  // Validation loss of the robot's local-only model.
};

// IPR in [0, 1]. INVALID_ARGUMENT for an empty fleet.
StatusOr<double> IncentivizedParticipationRate(std::span<const RobotLosses> robots);

}  // namespace fedec::fl

#endif  // FEDEC_COMMON_FL_IPR_H_
