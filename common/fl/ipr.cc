#include "common/fl/ipr.h"

namespace fedec::fl {

StatusOr<double> IncentivizedParticipationRate(std::span<const RobotLosses> robots) {
  if (robots.empty()) return InvalidArgumentError("IPR of an empty fleet");
  int64_t gained = 0;
  for (const RobotLosses& r : robots) {
    if (r.fl_loss < r.local_loss) ++gained;  // False for NaN on either side.
  }
  return static_cast<double>(gained) / static_cast<double>(robots.size());
}

}  // namespace fedec::fl
