// The simulator's angle constant: pi as a float, one definition for every file of the
// world (they are compiled together in unity batches, where file-local copies collide).
//
// Thread-safety: a constant.
#ifndef FEDEC_TOOLS_SIM_ANGLES_H_
#define FEDEC_TOOLS_SIM_ANGLES_H_

namespace fedec::sim {

// Pi rounded to double, then to float: the value static_cast<float>(CV_PI) had.
inline constexpr float kPi = static_cast<float>(3.14159265358979323846);

}  // namespace fedec::sim

#endif  // FEDEC_TOOLS_SIM_ANGLES_H_
