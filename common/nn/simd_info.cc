#include "common/nn/simd_info.h"

#include <Eigen/Core>

namespace fedec::nn {

std::string EigenSimdInUse() { return Eigen::SimdInstructionSetsInUse(); }

}  // namespace fedec::nn
