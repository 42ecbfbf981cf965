// Safetensors import and export of a ModelState, so that a PyTorch state_dict saved by
// the peer (peer/torch_models.py) loads in fedec and back.
//
// File layout (https://github.com/huggingface/safetensors, version-free by design):
//   bytes [0, 8)        N, the header length, unsigned 64-bit little-endian
//   bytes [8, 8+N)      the header: a UTF-8 JSON object; each key is a tensor name whose
//                       value is {"dtype": "F32", "shape": [d0, ...], "data_offsets":
//                       [begin, end]}; the optional key "__metadata__" maps strings to
//                       strings. Trailing spaces pad the header to a multiple of 8.
//   bytes [8+N, EOF)    the data buffer; a tensor's bytes are [begin, end) relative to
//                       its start, little-endian, row-major. Tensors tile the buffer
//                       exactly: no gaps, no overlaps.
//
// The reader checks, before touching any tensor data: the file holds 8 bytes; N fits in
// the file and below kMaxHeaderBytes; the header is a JSON object; every entry has a
// known dtype, a shape of non-negative integers whose element count does not overflow,
// and offsets with begin <= end <= buffer size and end - begin = elements * dtype size;
// the entries tile the buffer. Every error names the entry and the offending value.
//
// fedec keeps float32 only. PyTorch's BatchNorm "num_batches_tracked" (I64, shape [])
// is skipped on import and written as 0 on export next to each "running_var", so that
// torch's load_state_dict(strict=True) accepts fedec's files.
//
// Thread-safety: pure functions.
#ifndef FEDEC_COMMON_NN_SAFETENSORS_H_
#define FEDEC_COMMON_NN_SAFETENSORS_H_

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/statusor.h"
#include "common/tensor/model_state.h"

namespace fedec::nn {

inline constexpr uint64_t kMaxSafetensorsHeaderBytes = 100u << 20;

struct SafetensorsEntry {
  std::string name;
  std::string dtype;  // "F32", "I64", ...
  std::vector<int64_t> shape;
  std::string_view bytes;  // Points into the parsed buffer.
};

struct SafetensorsFile {
  std::vector<SafetensorsEntry> entries;  // In data-offset order.
  std::map<std::string, std::string> metadata;
};

// Parses and validates `file` (see above). The entries point into `file`, which must
// outlive the result.
StatusOr<SafetensorsFile> ParseSafetensors(std::string_view file);

// The F32 values of one entry. REQUIRES: entry.dtype == "F32".
std::vector<float> SafetensorsFloats(const SafetensorsEntry& entry);

// Serialises `state` as F32 tensors in its order (plus num_batches_tracked, see above).
// `metadata` goes to "__metadata__".
std::string WriteSafetensors(const tensor::ModelState& state,
                             const std::map<std::string, std::string>& metadata = {});

// Fills the values of `state` (whose names, shapes and is_parameter flags define the
// expected layout, e.g. a freshly built model's) from a safetensors file: every tensor of
// `state` must be present as F32 with the same shape; names not in `state` other than
// "*num_batches_tracked" are errors. On error `state` is unchanged.
Status ImportSafetensors(std::string_view file, tensor::ModelState* state);

}  // namespace fedec::nn

#endif  // FEDEC_COMMON_NN_SAFETENSORS_H_
