#include "common/nn/safetensors.h"

#include <cstring>

#include "gtest/gtest.h"

namespace fedec::nn {
namespace {

tensor::ModelState SmallState() {
  tensor::ModelState s;
  s.tensors.push_back({"a.weight", {2, 3}, {1, 2, 3, 4, 5, 6}, true});
  s.tensors.push_back({"bn.running_var", {2}, {0.5f, 2.0f}, false});
  s.tensors.push_back({"c", {}, {7.0f}, true});
  return s;
}

std::string File(const std::string& header, const std::string& data) {
  std::string out(8, '\0');
  const uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) out[static_cast<size_t>(i)] = static_cast<char>((n >> (8 * i)) & 0xff);
  return out + header + data;
}

TEST(Safetensors, RoundTripKeepsNamesShapesAndValues) {
  const tensor::ModelState state = SmallState();
  const std::string bytes = WriteSafetensors(state, {{"preset", "test"}});
  tensor::ModelState loaded = SmallState();
  for (auto& t : loaded.tensors) std::fill(t.values.begin(), t.values.end(), 0.0f);
  ASSERT_TRUE(ImportSafetensors(bytes, &loaded).ok());
  // Exact on every CPU: safetensors keeps the F32 bytes, and the import copies them back.
  EXPECT_EQ(loaded, state);
  StatusOr<SafetensorsFile> parsed = ParseSafetensors(bytes);
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(parsed->metadata.at("preset"), "test");
  // num_batches_tracked is written next to each running_var, as I64 scalar 0.
  bool found = false;
  for (const auto& e : parsed->entries) {
    if (e.name == "bn.num_batches_tracked") {
      found = true;
      EXPECT_EQ(e.dtype, "I64");
      EXPECT_TRUE(e.shape.empty());
    }
  }
  EXPECT_TRUE(found);
}

TEST(Safetensors, HeaderIsPaddedToEightBytes) {
  const std::string bytes = WriteSafetensors(SmallState());
  uint64_t n = 0;
  std::memcpy(&n, bytes.data(), 8);
  EXPECT_EQ(n % 8, 0u);
}

TEST(Safetensors, ImportRejectsWrongShapeMissingAndUnknownTensors) {
  tensor::ModelState state = SmallState();
  tensor::ModelState other = state;
  other.tensors[0].shape = {3, 2};
  EXPECT_FALSE(ImportSafetensors(WriteSafetensors(other), &state).ok());
  other = state;
  other.tensors.pop_back();
  EXPECT_FALSE(ImportSafetensors(WriteSafetensors(other), &state).ok());
  other = state;
  other.tensors.push_back({"extra", {1}, {1.0f}, true});
  Status s = ImportSafetensors(WriteSafetensors(other), &state);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("extra"), std::string::npos) << s;
  EXPECT_EQ(state, SmallState());  // Unchanged on error.
}

struct MalformedCase {
  const char* name;
  std::string file;
  const char* message_part;
};

class SafetensorsMalformed : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(SafetensorsMalformed, IsRejectedWithAClearError) {
  StatusOr<SafetensorsFile> r = ParseSafetensors(GetParam().file);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find(GetParam().message_part), std::string::npos)
      << r.status();
}

const std::string k8(8, 'x');

INSTANTIATE_TEST_SUITE_P(
    Cases, SafetensorsMalformed,
    ::testing::Values(
        MalformedCase{"TooShort", "abc", "no header length"},
        MalformedCase{"HeaderLongerThanFile", std::string("\xff\x00\x00\x00\x00\x00\x00\x00", 8) + "{}",
                      "exceeds"},
        MalformedCase{"HugeHeaderLength", std::string(8, '\xff'), "exceeds"},
        MalformedCase{"NotJson", File("{nope", ""), "not JSON"},
        MalformedCase{"NotAnObject", File("[1,2]", ""), "not a JSON object"},
        MalformedCase{"EntryNotObject", File(R"({"a":1})", ""), "not an object"},
        MalformedCase{"NoDtype", File(R"({"a":{"shape":[1],"data_offsets":[0,4]}})", "xxxx"),
                      "no dtype"},
        MalformedCase{"UnknownDtype",
                      File(R"({"a":{"dtype":"F33","shape":[1],"data_offsets":[0,4]}})", "xxxx"),
                      "unknown dtype"},
        MalformedCase{"NegativeDim",
                      File(R"({"a":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", "xxxx"),
                      "non-negative"},
        MalformedCase{"OverflowingShape",
                      File(R"({"a":{"dtype":"F32","shape":[4294967296,4294967296],"data_offsets":[0,4]}})",
                           "xxxx"),
                      "overflows"},
        MalformedCase{"BadOffsets",
                      File(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0]}})", "xxxx"),
                      "data_offsets"},
        MalformedCase{"ReversedOffsets",
                      File(R"({"a":{"dtype":"F32","shape":[0],"data_offsets":[4,0]}})", "xxxx"),
                      "offsets"},
        MalformedCase{"SizeMismatch",
                      File(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,4]}})", "xxxx"),
                      "4 bytes for shape"},
        MalformedCase{"BeyondBuffer",
                      File(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", "xxxx"),
                      "beyond the data buffer"},
        MalformedCase{"Gap",
                      File(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", k8),
                      "tile"},
        MalformedCase{"Overlap",
                      File(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},"b":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})",
                           "xxxx"),
                      "tile"},
        MalformedCase{"TrailingBytes",
                      File(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", k8),
                      "cover 4 of 8"},
        MalformedCase{"MetadataNotStrings", File(R"({"__metadata__":{"k":1}})", ""),
                      "not a string"}),
    [](const ::testing::TestParamInfo<MalformedCase>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace fedec::nn
