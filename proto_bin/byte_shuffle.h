// Byte shuffling: the transposition of an array of `width`-byte elements so that byte 0
// of every element comes first, then byte 1, and so on (Blosc's shuffle filter). The high
// bytes of floats and of small integers are alike across elements, so zlib finds far more
// to compress in the shuffled order. A tail shorter than one element stays in place.
//
// Thread-safety: pure functions.
#ifndef FEDEC_PROTO_BIN_BYTE_SHUFFLE_H_
#define FEDEC_PROTO_BIN_BYTE_SHUFFLE_H_

#include <cstddef>
#include <string>
#include <string_view>

namespace fedec::proto {

std::string ShuffleBytes(std::string_view data, size_t width);
std::string UnshuffleBytes(std::string_view data, size_t width);

}  // namespace fedec::proto

#endif  // FEDEC_PROTO_BIN_BYTE_SHUFFLE_H_
