// IEEE 754 binary16 ("fp16") conversion in portable C++: float -> half rounds to nearest,
// ties to even, with subnormals, overflow to infinity and NaN kept NaN; half -> float is
// exact. Used by the fp16 tensor codec and the fp16 values of sparse updates.
//
// Thread-safety: pure functions.
#ifndef FEDEC_PROTO_BIN_HALF_FLOAT_H_
#define FEDEC_PROTO_BIN_HALF_FLOAT_H_

#include <cstdint>

namespace fedec::proto {

uint16_t FloatToHalf(float value);
float HalfToFloat(uint16_t half);
// FloatToHalf then HalfToFloat: what a value becomes once sent as fp16.
inline float RoundToHalf(float value) { return HalfToFloat(FloatToHalf(value)); }

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_HALF_FLOAT_H_
