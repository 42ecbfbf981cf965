// MakeSyntheticBatch: an in-memory training batch of a model preset, drawn as the
// PyTorch peer's make_batch draws it, for benchmarks that need a training step without
// a dataset (`fedec bench train`, `fedec bench codecs --train-steps`).
//
// Thread-safety: a pure function of its arguments.
#ifndef FEDEC_TOOLS_FEDEC_SYNTHETIC_BATCH_H_
#define FEDEC_TOOLS_FEDEC_SYNTHETIC_BATCH_H_

#include <cstdint>

#include "common/models/model.h"
#include "common/models/presets.h"

namespace fedec::tools {

models::Batch MakeSyntheticBatch(const models::PresetInfo& preset, int batch, uint64_t seed);

}  // namespace fedec::tools

#endif  // FEDEC_TOOLS_FEDEC_SYNTHETIC_BATCH_H_
