// The committed ONNX file (tests/data/embed/resnet18_grid.onnx) is a torchvision
// ResNet-18 without its classifier, with random weights on a power-of-two grid, exported
// by tools/scripts/export_resnet18_onnx.py --weights random --seed 7 --golden, which also
// wrote the inputs and PyTorch's outputs used here (CI has no PyTorch).
#include "common/embed/onnx_embedder.h"

#include <cmath>
#include <cstring>
#include <fstream>

#include "gtest/gtest.h"

namespace fedec::embed {
namespace {

const std::string kDir = std::string(FEDEC_SOURCE_DIR) + "/tests/data/embed/";

std::vector<float> ReadFloats(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << path;
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<float> out(bytes.size() / 4);
  std::memcpy(out.data(), bytes.data(), out.size() * 4);  // Little-endian host.
  return out;
}

TEST(OnnxEmbedder, MatchesPyTorchOnTheCommittedInputs) {
  auto embedder = OnnxEmbedder::Load(kDir + "resnet18_grid.onnx");
  ASSERT_TRUE(embedder.ok()) << embedder.status();
  const std::vector<float> inputs = ReadFloats(kDir + "inputs_f32.bin");
  const std::vector<float> want = ReadFloats(kDir + "outputs_f32.bin");
  const size_t per_input = 3 * 224 * 224;
  ASSERT_EQ(inputs.size() % per_input, 0u);
  const size_t n = inputs.size() / per_input;
  ASSERT_EQ(want.size(), n * 512);
  ASSERT_GE(n, 1u);
  float worst = 0, largest = 0;
  for (size_t i = 0; i < n; ++i) {
    const int shape[4] = {1, 3, 224, 224};
    cv::Mat blob(4, shape, CV_32F, const_cast<float*>(inputs.data() + i * per_input));
    auto got = (*embedder)->Forward(blob);
    ASSERT_TRUE(got.ok()) << got.status();
    ASSERT_EQ(got->size(), 512u);
    for (size_t k = 0; k < 512; ++k) {
      worst = std::max(worst, std::abs((*got)[k] - want[i * 512 + k]));
      largest = std::max(largest, std::abs(want[i * 512 + k]));
    }
  }
  std::printf("onnx: %zu inputs, max |opencv - torch| = %.3g (outputs up to %.3g)\n", n, worst,
              largest);
  EXPECT_LE(worst, 1e-4f);
  EXPECT_GT(largest, 0.1f);  // The network is not dead: the comparison means something.
}

TEST(OnnxEmbedder, PreprocessNormalisesPerChannelInRgbOrder) {
  // A uniform BGR image (B=255, G=0, R=128) gives a constant plane per channel.
  cv::Mat bgr(30, 40, CV_8UC3, cv::Scalar(255, 0, 128));
  cv::Mat blob = OnnxEmbedder::Preprocess(bgr);
  ASSERT_EQ(blob.dims, 4);
  EXPECT_EQ(blob.size[1], 3);
  EXPECT_EQ(blob.size[2], 224);
  const float r = blob.ptr<float>(0, 0)[100], g = blob.ptr<float>(0, 1)[100];
  const float b = blob.ptr<float>(0, 2)[100];
  EXPECT_NEAR(r, (128 / 255.0f - 0.485f) / 0.229f, 1e-5f);
  EXPECT_NEAR(g, (0 - 0.456f) / 0.224f, 1e-5f);
  EXPECT_NEAR(b, (1 - 0.406f) / 0.225f, 1e-5f);
}

TEST(OnnxEmbedder, RejectsAFileThatIsNotAnOnnxModel) {
  const std::string path = ::testing::TempDir() + "not_a_model.onnx";
  std::ofstream(path) << "this is not protobuf";
  auto embedder = OnnxEmbedder::Load(path);
  ASSERT_FALSE(embedder.ok());
  EXPECT_NE(embedder.status().message().find(path), std::string::npos) << embedder.status();
}

}  // namespace
}  // namespace fedec::embed
