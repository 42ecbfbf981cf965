#include "server/federation.h"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <thread>

#include "fmt/format.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "proto_bin/blob_format.h"
#include "proto_bin/update_codec.h"
#include "server/server_config.h"
#include "server/server_daemon.h"

namespace fedec::server {
namespace {

using ::testing::HasSubstr;
using std::chrono::milliseconds;
using std::chrono::seconds;

tensor::ModelState ModelOf(float value) {
  tensor::ModelState m;
  m.tensors.push_back({"w", {3}, {value, value, value}, true});
  return m;
}

std::vector<float> EmbeddingNear(float x) { return {x, 1, 1, 1}; }

// A real StateStore in a temporary directory and a Federation over it, on a fake clock.
class FederationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/fedec_federation_test.XXXXXX";
    dir_ = ::mkdtemp(tmpl);
    options_.policy = RoundPolicy{4, 2, seconds(60)};
    options_.fed_ec.eps = 1.0;
    options_.fed_ec.embedding_limits.dim = 4;
    options_.layout = ModelOf(0);
    Reopen();
  }
  void TearDown() override {
    federation_.reset();
    store_.reset();
    std::system(("rm -rf " + dir_).c_str());
  }
  void Reopen() {
    federation_.reset();
    store_.reset();
    auto store = StateStore::Open(dir_);
    ASSERT_TRUE(store.ok()) << store.status();
    store_ = std::move(*store);
    auto f = Federation::Create(store_.get(), options_, &clock_);
    ASSERT_TRUE(f.ok()) << f.status();
    federation_ = std::move(*f);
  }
  proto::UploadBegin Begin(const std::string& robot, int64_t round, const std::string& blob,
                           float embedding_x) {
    proto::UploadBegin b;
    b.round = static_cast<uint64_t>(round);
    b.robot_id = robot;
    b.num_samples = 100;
    b.embedding = EmbeddingNear(embedding_x);
    b.blob_sha256 = proto::Sha256Of(blob);
    b.total_bytes = blob.size();
    b.chunk_size_bytes = 64;
    return b;
  }
  // Uploads `blob` whole; returns the final AppendChunk status.
  Status Upload(const std::string& robot, int64_t round, const std::string& blob,
                float embedding_x) {
    StatusOr<int64_t> offset = federation_->BeginUpload(robot, Begin(robot, round, blob, embedding_x));
    if (!offset.ok()) return offset.status();
    if (*offset == static_cast<int64_t>(blob.size())) return OkStatus();
    proto::UploadChunk chunk{static_cast<uint64_t>(round), static_cast<uint64_t>(*offset),
                             blob.substr(*offset)};
    return federation_->AppendChunk(robot, chunk).status();
  }
  static std::string FullBlob(float value) {
    return proto::EncodeBlob(ModelOf(value), proto::BlobKind::kFull, 0);
  }
  float ValueOf(const proto::ModelMsg& msg) {
    auto blob = proto::DecodeBlob(msg.blob);
    EXPECT_TRUE(blob.ok()) << blob.status();
    return blob.ok() ? blob->state.tensors[0].values[0] : NAN;
  }

  std::string dir_;
  base::FakeClock clock_;
  FederationOptions options_;
  std::unique_ptr<StateStore> store_;
  std::unique_ptr<Federation> federation_;
};

TEST_F(FederationTest, RoundOfFourRobotsInTwoEnvironmentsGivesTwoClusterModels) {
  EXPECT_EQ(federation_->open_round(), 1);
  ASSERT_TRUE(Upload("a1", 1, FullBlob(1), 0.0f).ok());
  ASSERT_TRUE(Upload("a2", 1, FullBlob(3), 0.2f).ok());
  ASSERT_TRUE(Upload("b1", 1, FullBlob(10), 10.0f).ok());
  EXPECT_FALSE(*federation_->CloseRoundIfDue()) << "3 of 4 in, deadline not passed";
  ASSERT_TRUE(Upload("b2", 1, FullBlob(20), 10.1f).ok());
  ASSERT_TRUE(*federation_->CloseRoundIfDue());
  EXPECT_EQ(federation_->open_round(), 2);

  StatusOr<proto::ModelMsg> a = federation_->WaitForModel("a1", 0, milliseconds(10));
  StatusOr<proto::ModelMsg> b = federation_->WaitForModel("b2", 0, milliseconds(10));
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->round, 1u);
  EXPECT_NE(a->cluster_id, b->cluster_id);
  EXPECT_FLOAT_EQ(ValueOf(*a), 2.0f);   // (1 + 3) / 2, equal sample counts.
  EXPECT_FLOAT_EQ(ValueOf(*b), 15.0f);  // (10 + 20) / 2.
  nlohmann::json status = nlohmann::json::parse(federation_->StatusJson());
  EXPECT_EQ(status["round"], 2);
  EXPECT_EQ(status["robots"].size(), 4u);
}

TEST_F(FederationTest, InterruptedUploadResumesAtTheDurableOffsetAcrossARestart) {
  std::string blob = FullBlob(5);
  ASSERT_EQ(*federation_->BeginUpload("a1", Begin("a1", 1, blob, 0)), 0);
  proto::UploadChunk first{1, 0, blob.substr(0, 40)};
  ASSERT_EQ(*federation_->AppendChunk("a1", first), 40);
  Reopen();  // The server restarts between two chunks.
  EXPECT_EQ(*federation_->BeginUpload("a1", Begin("a1", 1, blob, 0)), 40);
  proto::UploadChunk rest{1, 40, blob.substr(40)};
  EXPECT_EQ(*federation_->AppendChunk("a1", rest), static_cast<int64_t>(blob.size()));
  EXPECT_EQ(*federation_->BeginUpload("a1", Begin("a1", 1, blob, 0)),
            static_cast<int64_t>(blob.size()))
      << "a duplicate after a lost ACK is answered as committed";
}

TEST_F(FederationTest, AcknowledgedUploadsSurviveARestartAndStillCount) {
  ASSERT_TRUE(Upload("a1", 1, FullBlob(1), 0).ok());
  ASSERT_TRUE(Upload("a2", 1, FullBlob(3), 0.2f).ok());
  Reopen();
  clock_.Advance(seconds(61));
  ASSERT_TRUE(*federation_->CloseRoundIfDue()) << "quorum of 2 met by recovered uploads";
  StatusOr<proto::ModelMsg> a = federation_->WaitForModel("a1", 0, milliseconds(10));
  ASSERT_TRUE(a.ok());
  EXPECT_FLOAT_EQ(ValueOf(*a), 2.0f);
}

TEST_F(FederationTest, NanUpdateIsRefusedAndNotCounted) {
  tensor::ModelState poisoned = ModelOf(1);
  poisoned.tensors[0].values[1] = std::numeric_limits<float>::quiet_NaN();
  Status s = Upload("a1", 1, proto::EncodeBlob(poisoned, proto::BlobKind::kFull, 0), 0);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()), HasSubstr("a1"));
  nlohmann::json status = nlohmann::json::parse(federation_->StatusJson());
  EXPECT_EQ(status["uploads_in_round"], 0);
}

TEST_F(FederationTest, RefusedUpdateIsNotCountedAfterARestartAndMayBeReplaced) {
  // Found by tests/reliability (D6): a refused upload stayed committed in the store, so
  // recovery counted it and the robot could never send a valid one.
  tensor::ModelState poisoned = ModelOf(1);
  poisoned.tensors[0].values[1] = std::numeric_limits<float>::quiet_NaN();
  const std::string bad = proto::EncodeBlob(poisoned, proto::BlobKind::kFull, 0);
  ASSERT_EQ(Upload("a1", 1, bad, 0.0f).code(), StatusCode::kInvalidArgument);
  Reopen();
  nlohmann::json status = nlohmann::json::parse(federation_->StatusJson());
  EXPECT_EQ(status["uploads_in_round"], 0);
  EXPECT_TRUE(Upload("a1", 1, FullBlob(2), 0.0f).ok()) << "a corrected update is accepted";
  EXPECT_EQ(nlohmann::json::parse(federation_->StatusJson())["uploads_in_round"], 1);
}

TEST_F(FederationTest, WrongLayoutIsRefused) {
  tensor::ModelState other;
  other.tensors.push_back({"w", {1, 3}, {1, 1, 1}, true});
  Status s = Upload("a1", 1, proto::EncodeBlob(other, proto::BlobKind::kFull, 0), 0);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()), HasSubstr("shape [1, 3], expected [3]"));
  tensor::ModelState bigger;
  bigger.tensors.push_back({"w", {4}, {1, 1, 1, 1}, true});
  s = Upload("a2", 1, proto::EncodeBlob(bigger, proto::BlobKind::kFull, 0), 0);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << "refused by the element cap first";
}

TEST_F(FederationTest, ManifestForAnotherRobotIsRefused) {
  std::string blob = FullBlob(1);
  StatusOr<int64_t> r = federation_->BeginUpload("a1", Begin("b1", 1, blob, 0));
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(r.status().message()), HasSubstr("robot a1 sent an upload manifest for robot b1"));
}

TEST_F(FederationTest, StragglerAfterTheDeadlineGetsStaleRound) {
  ASSERT_TRUE(Upload("a1", 1, FullBlob(1), 0).ok());
  ASSERT_TRUE(Upload("a2", 1, FullBlob(1), 0.1f).ok());
  std::string blob = FullBlob(7);
  ASSERT_EQ(*federation_->BeginUpload("slow", Begin("slow", 1, blob, 5)), 0);
  clock_.Advance(seconds(60));
  ASSERT_TRUE(*federation_->CloseRoundIfDue());
  proto::UploadChunk late{1, 0, blob};
  EXPECT_EQ(federation_->AppendChunk("slow", late).status().code(), StatusCode::kOutOfRange);
  EXPECT_EQ(federation_->BeginUpload("slow", Begin("slow", 1, blob, 5)).status().code(),
            StatusCode::kOutOfRange);
}

TEST_F(FederationTest, RoundBelowQuorumAtTheDeadlineIsSkipped) {
  ASSERT_TRUE(Upload("a1", 1, FullBlob(1), 0).ok());
  clock_.Advance(seconds(60));
  ASSERT_TRUE(*federation_->CloseRoundIfDue());
  EXPECT_EQ(federation_->open_round(), 2);
  StatusOr<proto::ModelMsg> m = federation_->WaitForModel("a1", 0, milliseconds(10));
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->round, 1u);
  EXPECT_EQ(m->cluster_id, proto::kNoiseCluster) << "keep your own model";
}

TEST_F(FederationTest, RobotWithNothingInTheRoundHearsTheRoundAtOnce) {
  StatusOr<proto::ModelMsg> m = federation_->WaitForModel("new", 0, seconds(3600));
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->round, 0u) << "no round closed yet: upload for round 1";
}

TEST_F(FederationTest, ModelWaitEndsWhenTheRoundCloses) {
  ASSERT_TRUE(Upload("a1", 1, FullBlob(1), 0).ok());
  ASSERT_TRUE(Upload("a2", 1, FullBlob(3), 0.1f).ok());
  std::thread closer([&] {
    ASSERT_TRUE(Upload("b1", 1, FullBlob(1), 10).ok());
    ASSERT_TRUE(Upload("b2", 1, FullBlob(1), 10.1f).ok());
    ASSERT_TRUE(*federation_->CloseRoundIfDue());
  });
  StatusOr<proto::ModelMsg> m = federation_->WaitForModel("a1", 0, seconds(30));
  closer.join();
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->round, 1u);
  EXPECT_FLOAT_EQ(ValueOf(*m), 2.0f);
}

TEST_F(FederationTest, DeltaUploadIsRebuiltAgainstTheRobotsClusterModel) {
  ASSERT_TRUE(Upload("a1", 1, FullBlob(1), 0).ok());
  ASSERT_TRUE(Upload("a2", 1, FullBlob(3), 0.1f).ok());
  ASSERT_TRUE(Upload("b1", 1, FullBlob(10), 10).ok());
  ASSERT_TRUE(Upload("b2", 1, FullBlob(10), 10.1f).ok());
  ASSERT_TRUE(*federation_->CloseRoundIfDue());
  // Round 2: both a-robots send +1 against their cluster model (2.0).
  auto delta = proto::ComputeDelta(ModelOf(3), ModelOf(2));
  ASSERT_TRUE(delta.ok());
  std::string update = proto::EncodeBlob(*delta, proto::BlobKind::kUpdate, 1);
  ASSERT_TRUE(Upload("a1", 2, update, 0).ok());
  ASSERT_TRUE(Upload("a2", 2, update, 0.1f).ok());
  ASSERT_TRUE(Upload("b1", 2, FullBlob(10), 10).ok());
  ASSERT_TRUE(Upload("b2", 2, FullBlob(10), 10.1f).ok());
  ASSERT_TRUE(*federation_->CloseRoundIfDue());
  StatusOr<proto::ModelMsg> m = federation_->WaitForModel("a1", 1, milliseconds(10));
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->round, 2u);
  EXPECT_FLOAT_EQ(ValueOf(*m), 3.0f);
}

TEST_F(FederationTest, DeltaAgainstAnUnknownBaseAsksForAFullModel) {
  auto delta = proto::ComputeDelta(ModelOf(3), ModelOf(2));
  std::string update = proto::EncodeBlob(*delta, proto::BlobKind::kUpdate, 7);
  Status s = Upload("a1", 1, update, 0);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()), HasSubstr("send a full model"));
}

TEST_F(FederationTest, JoiningRobotGetsTheNearestClusterModel) {
  EXPECT_EQ(federation_->Join("new", proto::Join{10, EmbeddingNear(0)}).status().code(),
            StatusCode::kNotFound);
  ASSERT_TRUE(Upload("a1", 1, FullBlob(1), 0).ok());
  ASSERT_TRUE(Upload("a2", 1, FullBlob(3), 0.1f).ok());
  ASSERT_TRUE(Upload("b1", 1, FullBlob(10), 10).ok());
  ASSERT_TRUE(Upload("b2", 1, FullBlob(20), 10.1f).ok());
  ASSERT_TRUE(*federation_->CloseRoundIfDue());
  StatusOr<proto::ModelMsg> near_b = federation_->Join("new", proto::Join{10, EmbeddingNear(10.3f)});
  ASSERT_TRUE(near_b.ok()) << near_b.status();
  EXPECT_FLOAT_EQ(ValueOf(*near_b), 15.0f);
  StatusOr<proto::ModelMsg> far = federation_->Join("new", proto::Join{10, EmbeddingNear(50)});
  ASSERT_TRUE(far.ok());
  EXPECT_EQ(far->cluster_id, proto::kNoiseCluster);
  Reopen();  // The join index is rebuilt from the stored round.
  StatusOr<proto::ModelMsg> again = federation_->Join("new", proto::Join{10, EmbeddingNear(0.05f)});
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_FLOAT_EQ(ValueOf(*again), 2.0f);
}

TEST_F(FederationTest, FedAvgClusteringAveragesEveryRobotAndHandsJoinersTheGlobalModel) {
  ServerConfig config;
  config.clustering = "fedavg";
  config.model = "badgr-lite";
  StatusOr<FederationOptions> fedavg = FederationOptionsFor(config);
  ASSERT_TRUE(fedavg.ok()) << fedavg.status();
  options_.fed_ec.single_cluster = fedavg->fed_ec.single_cluster;
  Reopen();
  ASSERT_TRUE(Upload("a1", 1, FullBlob(1), 0).ok());
  ASSERT_TRUE(Upload("a2", 1, FullBlob(3), 0.1f).ok());
  ASSERT_TRUE(Upload("b1", 1, FullBlob(10), 10).ok());
  ASSERT_TRUE(Upload("b2", 1, FullBlob(22), 10.1f).ok());
  ASSERT_TRUE(*federation_->CloseRoundIfDue());
  StatusOr<proto::ModelMsg> a = federation_->WaitForModel("a1", 0, milliseconds(10));
  StatusOr<proto::ModelMsg> b = federation_->WaitForModel("b2", 0, milliseconds(10));
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->cluster_id, b->cluster_id);
  EXPECT_FLOAT_EQ(ValueOf(*a), 9.0f);  // (1 + 3 + 10 + 22) / 4: one global model.
  // Even far from every robot (noise under Fed-EC), a joiner gets the global model.
  StatusOr<proto::ModelMsg> far = federation_->Join("new", proto::Join{10, EmbeddingNear(50)});
  ASSERT_TRUE(far.ok()) << far.status();
  EXPECT_EQ(far->cluster_id, a->cluster_id);
  EXPECT_FLOAT_EQ(ValueOf(*far), 9.0f);
}

TEST_F(FederationTest, ClusterIdentitiesStayStableAcrossRounds) {
  for (int round = 1; round <= 2; ++round) {
    // The b-robots upload first in round 2, so DBSCAN numbers the clusters the other way.
    std::vector<std::pair<std::string, float>> order = {{"a1", 0}, {"a2", 0.1f}, {"b1", 10}, {"b2", 10.1f}};
    if (round == 2) std::swap(order[0], order[2]), std::swap(order[1], order[3]);
    for (const auto& [robot, x] : order) ASSERT_TRUE(Upload(robot, round, FullBlob(x), x).ok());
    ASSERT_TRUE(*federation_->CloseRoundIfDue());
  }
  nlohmann::json status = nlohmann::json::parse(federation_->StatusJson());
  std::map<std::string, int> cluster;
  for (const auto& r : status["robots"]) cluster[r["id"]] = r["cluster"];
  EXPECT_EQ(cluster["a1"], cluster["a2"]);
  EXPECT_EQ(cluster["b1"], cluster["b2"]);
  EXPECT_EQ(status["clusters"].size(), 2u);
  EXPECT_LT(std::max(cluster["a1"], cluster["b1"]), 2) << "no fresh ids for the same groups";
}

}  // namespace
}  // namespace fedec::server

namespace fedec::server {
namespace {

class FederationBoundsTest : public FederationTest {
 protected:
  void SetUp() override {
    options_.max_model_sends = 1;
    options_.metrics = &metrics_;
    FederationTest::SetUp();
  }
  void CloseTwoClusterRound() {
    ASSERT_TRUE(Upload("a1", 1, FullBlob(1), 0.0f).ok());
    ASSERT_TRUE(Upload("a2", 1, FullBlob(3), 0.2f).ok());
    ASSERT_TRUE(Upload("b1", 1, FullBlob(10), 10.0f).ok());
    ASSERT_TRUE(Upload("b2", 1, FullBlob(20), 10.1f).ok());
    ASSERT_TRUE(*federation_->CloseRoundIfDue());
  }
  ServerMetrics metrics_;
};

TEST_F(FederationBoundsTest, ModelMessagesBeyondMaxModelSendsWaitForAPermit) {
  CloseTwoClusterRound();
  ModelSendPermit first;
  StatusOr<proto::ModelMsg> a = federation_->WaitForModel("a1", 0, milliseconds(10), &first);
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_TRUE(first.held());
  ModelSendPermit second;
  StatusOr<proto::ModelMsg> b = federation_->WaitForModel("b1", 0, milliseconds(10), &second);
  EXPECT_EQ(b.status().code(), StatusCode::kDeadlineExceeded) << "the one permit is held";
  EXPECT_FALSE(second.held());
  EXPECT_EQ(federation_->Join("new", proto::Join{10, EmbeddingNear(0)}, &second,
                              milliseconds(10)).status().code(),
            StatusCode::kUnavailable) << "a JOIN waits for a permit too";
  first = ModelSendPermit();  // The first model is sent.
  b = federation_->WaitForModel("b1", 0, milliseconds(10), &second);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_TRUE(second.held());
  EXPECT_FLOAT_EQ(ValueOf(*b), 15.0f);
}

TEST_F(FederationBoundsTest, CountsAcceptedAndRejectedUploadsAndTheRound) {
  ASSERT_TRUE(Upload("a1", 1, FullBlob(1), 0.0f).ok());
  EXPECT_EQ(Upload("a2", 2, FullBlob(1), 0.0f).code(), StatusCode::kOutOfRange);
  EXPECT_FALSE(Upload("a3", 1, FullBlob(std::numeric_limits<float>::quiet_NaN()), 0.0f).ok());
  EXPECT_FALSE(federation_->BeginUpload("a4", Begin("a5", 1, FullBlob(1), 0)).ok());
  ASSERT_TRUE(Upload("a2", 1, FullBlob(3), 0.2f).ok());
  ASSERT_TRUE(Upload("b1", 1, FullBlob(10), 10.0f).ok());
  clock_.Advance(seconds(5));
  ASSERT_TRUE(Upload("b2", 1, FullBlob(20), 10.1f).ok());
  ASSERT_TRUE(*federation_->CloseRoundIfDue());
  const std::string text = metrics_.Render();
  EXPECT_THAT(text, HasSubstr("\nfedec_uploads_accepted_total 4\n"));
  EXPECT_THAT(text, HasSubstr("{reason=\"stale_round\"} 1\n"));
  EXPECT_THAT(text, HasSubstr("{reason=\"invalid_update\"} 1\n"));
  EXPECT_THAT(text, HasSubstr("{reason=\"bad_manifest\"} 1\n"));
  EXPECT_THAT(text, HasSubstr("\nfedec_open_round 2\n"));
  EXPECT_THAT(text, HasSubstr("fedec_rounds_total{outcome=\"aggregated\"} 1\n"));
  EXPECT_THAT(text, HasSubstr("\nfedec_round_duration_seconds_sum 5\n"))
      << "first accepted upload to result, on the fake clock";
  EXPECT_THAT(text, HasSubstr("\nfedec_last_round_robots 4\n"));
  EXPECT_THAT(text, HasSubstr("\nfedec_last_round_clusters 2\n"));
}

}  // namespace
}  // namespace fedec::server
