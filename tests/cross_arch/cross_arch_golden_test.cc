// The blob and wire formats are byte-identical across CPU architectures: every golden set
// in tests/data/cross_arch/<arch>/ (written by make_cross_arch_golden on that architecture)
// is what this build encodes, and decodes here to the values it decoded to there.
//
// Exact comparisons of floats below: decoding a blob is bit copies (fp32), exact
// conversions (fp16 -> fp32) and at most one binary32 multiply and one add per value
// (int8: min + q * scale; sparse-int8: q * scale), and proto_bin is compiled with
// -ffp-contract=off, so that no CPU or compiler fuses them into an FMA: each operation is
// correctly rounded by IEEE 754 and gives the same bits on every x86-64 and aarch64 CPU.
// The inputs are integers times powers of two, exact everywhere (golden_cases.cc).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "common/base/files.h"
#include "proto_bin/blob_format.h"
#include "proto_bin/message_codec.h"
#include "tests/cross_arch/golden_cases.h"
#include "tests/proto_bin/test_util.h"

namespace fedec::cross_arch {
namespace {

const char* const kArchs[] = {"x86_64", "aarch64"};

std::string GoldenPath(const std::string& arch, const std::string& file) {
  return std::string(FEDEC_SOURCE_DIR) + "/tests/data/cross_arch/" + arch + "/" + file;
}

// The first differing byte, for a readable failure.
std::string FirstDifference(const std::string& a, const std::string& b) {
  size_t i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) ++i;
  return "sizes " + std::to_string(a.size()) + " vs " + std::to_string(b.size()) +
         ", first difference at byte " + std::to_string(i);
}

class CrossArchGolden : public ::testing::TestWithParam<const char*> {};

TEST_P(CrossArchGolden, BytesAreWhatThisBuildEncodes) {
  for (const GoldenCase& c : MakeGoldenCases()) {
    StatusOr<std::string> golden = base::ReadFile(GoldenPath(GetParam(), c.name + ".bin"));
    ASSERT_TRUE(golden.ok()) << golden.status().ToString();
    EXPECT_TRUE(*golden == c.bytes) << c.name << " written on " << GetParam()
                                    << " differs from this " << ArchName() << " build's: "
                                    << FirstDifference(*golden, c.bytes);
  }
}

TEST_P(CrossArchGolden, BlobsDecodeToTheValuesTheWriterDecoded) {
  for (const GoldenCase& c : MakeGoldenCases()) {
    if (c.kind != CaseKind::kBlob) continue;
    StatusOr<std::string> golden = base::ReadFile(GoldenPath(GetParam(), c.name + ".bin"));
    StatusOr<std::string> decoded =
        base::ReadFile(GoldenPath(GetParam(), c.name + ".decoded.f32"));
    ASSERT_TRUE(golden.ok() && decoded.ok()) << c.name;
    StatusOr<proto::Blob> blob = proto::DecodeBlob(*golden);
    ASSERT_TRUE(blob.ok()) << c.name << ": " << blob.status().ToString();
    // Bitwise equal (see the header comment); a mismatch names the first value.
    const std::string here = ValuesAsBytes(blob->state);
    EXPECT_TRUE(here == *decoded) << c.name << " from " << GetParam() << " decodes on "
                                  << ArchName() << " to other values: "
                                  << FirstDifference(here, *decoded);
    ASSERT_EQ(blob->state.tensors.size(), c.reference.tensors.size()) << c.name;
    for (size_t t = 0; t < c.reference.tensors.size(); ++t) {
      const auto& want = c.reference.tensors[t];
      const auto& got = blob->state.tensors[t];
      ASSERT_EQ(got.name, want.name);
      ASSERT_EQ(got.shape, want.shape);
      for (size_t i = 0; i < want.values.size(); ++i) {
        ASSERT_LE(std::fabs(got.values[i] - want.values[i]), c.tolerance[t])
            << c.name << " " << want.name << "[" << i << "]";
      }
    }
  }
}

TEST_P(CrossArchGolden, FramesDecodeToTheMessagesSent) {
  for (const GoldenCase& c : MakeGoldenCases()) {
    if (c.kind != CaseKind::kFrames) continue;
    StatusOr<std::string> golden = base::ReadFile(GoldenPath(GetParam(), c.name + ".bin"));
    ASSERT_TRUE(golden.ok()) << golden.status().ToString();
    proto::MessageReader reader;
    reader.StartEncryption(proto::testing::TestKey());
    std::vector<proto::Message> got;
    std::string_view rest = *golden;
    while (!rest.empty()) {
      StatusOr<size_t> used = reader.Feed(rest);
      ASSERT_TRUE(used.ok()) << c.name << ": " << used.status().ToString();
      rest.remove_prefix(*used);
      if (auto m = reader.TakeMessage()) got.push_back(std::move(*m));
    }
    // Message equality compares embeddings as floats: they are bit copies of the inputs.
    EXPECT_TRUE(got == c.messages) << c.name << " from " << GetParam() << ": "
                                   << got.size() << " messages";
  }
}

INSTANTIATE_TEST_SUITE_P(EveryArch, CrossArchGolden, ::testing::ValuesIn(kArchs),
                         [](const auto& info) { return std::string(info.param); });

}  // namespace
}  // namespace fedec::cross_arch
