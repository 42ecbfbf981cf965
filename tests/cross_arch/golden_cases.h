// Cross-architecture golden cases: fixed inputs, encoded by the product's own encoders
// (robot::EncodeUpdate, proto::EncodeBlob, proto::MessageWriter), so that a golden set
// written on one CPU architecture can be decoded and re-encoded on another.
//
// The sets live in tests/data/cross_arch/<arch>/ (x86_64 and aarch64), one file per case
// (<case>.bin) and, for blobs, the values this architecture decoded from it
// (<case>.decoded.f32: every tensor's values in blob order, little-endian binary32).
// make_cross_arch_golden writes a set; cross_arch_golden_test checks every set:
//   - the bytes equal what this build encodes from the same inputs (the formats are
//     byte-identical across architectures),
//   - this build decodes them to the same values the writing architecture decoded,
//   - the decoded values are within the codec's error of the inputs.
//
// Inputs are made from integers only (an LCG and exact powers of two), so that they are the
// same bits on every CPU before any encoder runs.
#ifndef FEDEC_TESTS_CROSS_ARCH_GOLDEN_CASES_H_
#define FEDEC_TESTS_CROSS_ARCH_GOLDEN_CASES_H_

#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "common/tensor/model_state.h"
#include "proto_bin/message.h"

namespace fedec::cross_arch {

enum class CaseKind { kBlob, kFrames };

struct GoldenCase {
  std::string name;     // File stem, e.g. "update_topk8".
  CaseKind kind = CaseKind::kBlob;
  std::string bytes;    // What this build encodes.
  // kBlob: the model the blob carries before encoding (for an update, the delta plus the
  // error-feedback residual it was cut from is not kept: `reference` is the delta), and
  // the largest |decoded - reference| the codec allows, per tensor, in `tolerance`.
  tensor::ModelState reference;
  std::vector<float> tolerance;
  // kFrames: the messages the frames carry, in order, sealed with testing key 0..31.
  std::vector<proto::Message> messages;
};

// The architecture this build targets: "x86_64", "aarch64" or "other".
const char* ArchName();

// Every case, freshly encoded by this build.
std::vector<GoldenCase> MakeGoldenCases();

// Every tensor's values of `state`, in order, as little-endian binary32 bytes.
std::string ValuesAsBytes(const tensor::ModelState& state);

// The fixed model the cases start from (a few named tensors of WayFAST-like shapes).
tensor::ModelState BaseModel();

}  // namespace fedec::cross_arch

#endif  // FEDEC_TESTS_CROSS_ARCH_GOLDEN_CASES_H_
