// UploadInProcess against a real Federation over a StateStore in a temporary directory:
// what it sends is seen through the store (the committed blob) and the federation's
// status (bytes_received counts every chunk byte, so a byte sent twice shows).
#include "server/inproc_upload.h"

#include <cstdlib>
#include <limits>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "proto_bin/blob_format.h"
#include "server/federation.h"
#include "server/state_store.h"

namespace fedec::server {
namespace {

using std::chrono::seconds;
using ::testing::HasSubstr;

// A model of `n` values, all `value`.
tensor::ModelState ModelOf(float value, int64_t n = 40) {
  tensor::ModelState m;
  m.tensors.push_back({"w", {n}, std::vector<float>(static_cast<size_t>(n), value), true});
  return m;
}

class UploadInProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char name[] = "/tmp/fedec_inproc_upload_test.XXXXXX";
    ASSERT_NE(::mkdtemp(name), nullptr);
    dir_ = name;
    FederationOptions options;
    options.policy = RoundPolicy{4, 2, seconds(60)};
    options.fed_ec.eps = 1.0;
    options.fed_ec.embedding_limits.dim = 4;
    options.layout = ModelOf(0);
    StatusOr<std::unique_ptr<StateStore>> store = StateStore::Open(dir_);
    ASSERT_TRUE(store.ok()) << store.status();
    store_ = std::move(*store);
    StatusOr<std::unique_ptr<Federation>> federation =
        Federation::Create(store_.get(), options, &clock_);
    ASSERT_TRUE(federation.ok()) << federation.status();
    federation_ = std::move(*federation);
  }
  void TearDown() override {
    federation_.reset();
    store_.reset();
    std::system(("rm -rf '" + dir_ + "'").c_str());
  }

  static proto::UploadBegin Begin(const std::string& robot, const std::string& blob,
                                  uint32_t chunk_size_bytes) {
    proto::UploadBegin b;
    b.round = 1;
    b.robot_id = robot;
    b.num_samples = 100;
    b.embedding = {0, 1, 1, 1};
    b.blob_sha256 = proto::Sha256Of(blob);
    b.total_bytes = blob.size();
    b.chunk_size_bytes = chunk_size_bytes;
    return b;
  }
  // The federation's bytes_received for `robot` (0 when it is not listed).
  uint64_t BytesReceived(const std::string& robot) const {
    const nlohmann::json status = nlohmann::json::parse(federation_->StatusJson());
    for (const auto& r : status["robots"]) {
      if (r["id"] == robot) return r["bytes_received"].get<uint64_t>();
    }
    return 0;
  }
  // The blob the store committed for `robot` in round 1, or "".
  std::string Committed(const std::string& robot) {
    StatusOr<std::string> blob = store_->ReadUploadBlob(1, robot);
    return blob.ok() ? *blob : std::string();
  }

  std::string dir_;
  base::FakeClock clock_;
  std::unique_ptr<StateStore> store_;
  std::unique_ptr<Federation> federation_;
};

TEST_F(UploadInProcessTest, SendsEveryByteOnceForChunkSizesAroundTheBlobsSize) {
  const std::string blob = proto::EncodeBlob(ModelOf(0.5f), proto::BlobKind::kFull, 0);
  ASSERT_GT(blob.size(), 64u);
  // An exact divisor: the last chunk ends at the blob's end, with nothing left over.
  uint32_t divisor = 0;
  for (uint32_t d = static_cast<uint32_t>(blob.size()) / 2; d >= 2 && divisor == 0; --d) {
    if (blob.size() % d == 0) divisor = d;
  }
  ASSERT_NE(divisor, 0u) << "the fixture's blob size " << blob.size() << " is prime";
  const uint32_t size = static_cast<uint32_t>(blob.size());
  const struct {
    const char* robot;
    uint32_t chunk_size_bytes;
  } cases[] = {
      {"one-chunk", size},           {"one-chunk-and-one-byte", size - 1},
      {"larger-chunk", size + 1000}, {"exact-multiple", divisor},
      {"many-small-chunks", 7},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.robot);
    StatusOr<uint64_t> sent =
        UploadInProcess(*federation_, Begin(c.robot, blob, c.chunk_size_bytes), blob);
    ASSERT_TRUE(sent.ok()) << sent.status();
    EXPECT_EQ(*sent, blob.size());
    EXPECT_EQ(BytesReceived(c.robot), blob.size()) << "no byte sent twice";
    EXPECT_EQ(Committed(c.robot), blob);
  }
}

TEST_F(UploadInProcessTest, ResumesFromTheDurableOffsetTheFederationAnswers) {
  const std::string blob = proto::EncodeBlob(ModelOf(0.5f), proto::BlobKind::kFull, 0);
  const proto::UploadBegin begin = Begin("a1", blob, 32);
  ASSERT_EQ(*federation_->BeginUpload("a1", begin), 0);
  const proto::UploadChunk first{1, 0, blob.substr(0, 50)};
  ASSERT_EQ(*federation_->AppendChunk("a1", first), 50);  // Then the link dropped.

  StatusOr<uint64_t> sent = UploadInProcess(*federation_, begin, blob);
  ASSERT_TRUE(sent.ok()) << sent.status();
  EXPECT_EQ(BytesReceived("a1"), blob.size()) << "only the bytes after offset 50 again";
  EXPECT_EQ(Committed("a1"), blob);
}

TEST_F(UploadInProcessTest, AnUploadAlreadyCommittedSendsNoChunk) {
  const std::string blob = proto::EncodeBlob(ModelOf(0.5f), proto::BlobKind::kFull, 0);
  ASSERT_TRUE(UploadInProcess(*federation_, Begin("a1", blob, 64), blob).ok());
  StatusOr<uint64_t> again = UploadInProcess(*federation_, Begin("a1", blob, 64), blob);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(*again, blob.size());
  EXPECT_EQ(BytesReceived("a1"), blob.size());
}

TEST_F(UploadInProcessTest, ARefusedUpdateReturnsTheFederationsErrorAndIsNotKept) {
  tensor::ModelState poisoned = ModelOf(0.5f);
  poisoned.tensors[0].values[3] = std::numeric_limits<float>::quiet_NaN();
  const std::string blob = proto::EncodeBlob(poisoned, proto::BlobKind::kFull, 0);
  StatusOr<uint64_t> sent = UploadInProcess(*federation_, Begin("a1", blob, 64), blob);
  ASSERT_FALSE(sent.ok());
  EXPECT_EQ(sent.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(sent.status().message()), HasSubstr("tensor 'w' value 3 is nan"));
  EXPECT_EQ(Committed("a1"), "") << "a refused upload is discarded";
}

TEST_F(UploadInProcessTest, AnUploadBeginForAnotherRoundIsRefusedBeforeAnyChunk) {
  const std::string blob = proto::EncodeBlob(ModelOf(0.5f), proto::BlobKind::kFull, 0);
  proto::UploadBegin begin = Begin("a1", blob, 64);
  begin.round = 7;
  StatusOr<uint64_t> sent = UploadInProcess(*federation_, begin, blob);
  ASSERT_FALSE(sent.ok());
  EXPECT_EQ(sent.status().code(), StatusCode::kOutOfRange) << sent.status();
  EXPECT_EQ(BytesReceived("a1"), 0u);
}

}  // namespace
}  // namespace fedec::server
