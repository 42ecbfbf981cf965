// PngHeader: the size and pixel format of a PNG file read from its first 33 bytes (the
// signature and the IHDR chunk), so that a dataset can be validated without decoding.
//
// Layout read (PNG 1.2 §5.2, §11.2.2; all integers big-endian):
//   bytes  0..7   signature 89 50 4E 47 0D 0A 1A 0A
//   bytes  8..11  IHDR length = 13          bytes 12..15  "IHDR"
//   bytes 16..19  width                     bytes 20..23  height
//   byte  24      bit depth (1, 2, 4, 8, 16) byte 25      colour type (0 grey, 2 RGB,
//                                                          3 palette, 4 grey+alpha, 6 RGBA)
//
// Thread-safety: pure function of the file.
#ifndef FEDEC_COMMON_DATA_PNG_HEADER_H_
#define FEDEC_COMMON_DATA_PNG_HEADER_H_

#include <cstdint>
#include <string>

#include "common/base/statusor.h"

namespace fedec::data {

struct PngHeader {
  uint32_t width = 0;
  uint32_t height = 0;
  int bit_depth = 0;
  int color_type = 0;

  // 1 for grey, 3 for RGB, ...; 0 for palette images.
  int channels() const;
};

// Errors: NOT_FOUND if the file is missing, INVALID_ARGUMENT if it is not a PNG or its
// header is truncated; messages name the path.
StatusOr<PngHeader> ReadPngHeader(const std::string& path);

}  // namespace fedec::data

#endif  // FEDEC_COMMON_DATA_PNG_HEADER_H_
