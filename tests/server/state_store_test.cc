#include "server/state_store.h"

#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "common/base/files.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace fedec::server {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr int64_t kBlobBytes = 20000;
constexpr int64_t kChunkBytes = 4096;

// A fresh directory per test, removed afterwards.
class StateStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "fedec_state_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::unique_ptr<StateStore> OpenStore(StateStoreOptions options = {}) {
    StatusOr<std::unique_ptr<StateStore>> s = StateStore::Open(dir_, std::move(options));
    CHECK_OK(s.status());
    return std::move(s).value();
  }

  std::string dir_;
};

// The deterministic blob of a robot.
std::string Blob(const std::string& robot, int64_t bytes = kBlobBytes) {
  std::mt19937 rng(static_cast<uint32_t>(std::hash<std::string>()(robot)));
  std::string out(static_cast<size_t>(bytes), '\0');
  for (char& c : out) c = static_cast<char>(rng());
  return out;
}

UploadManifest Manifest(int64_t round, const std::string& robot, const std::string& blob) {
  return {round, robot, {0.5f, -0.25f, 1.0f}, 700, static_cast<int64_t>(blob.size()),
          proto::Sha256Of(blob)};
}

// Sends the blob from `offset` in chunks; returns the final durable offset.
int64_t SendFrom(StateStore& store, const UploadManifest& m, const std::string& blob,
                 int64_t offset) {
  while (offset < m.total_bytes) {
    const int64_t n = std::min(kChunkBytes, m.total_bytes - offset);
    StatusOr<int64_t> next =
        store.AppendChunk(m.round, m.robot_id, offset, std::string_view(blob).substr(offset, n));
    CHECK_OK(next.status());
    offset = *next;
  }
  return offset;
}

TEST_F(StateStoreTest, UploadIsCommittedListedAndReadBackAfterReopen) {
  {
    auto store = OpenStore();
    ASSERT_TRUE(store->OpenRound(1).ok());
    const std::string blob = Blob("robot-1");
    const UploadManifest m = Manifest(1, "robot-1", blob);
    ASSERT_EQ(store->BeginUpload(m).value(), 0);
    EXPECT_EQ(SendFrom(*store, m, blob, 0), kBlobBytes);
    ASSERT_TRUE(store->CommitUpload(1, "robot-1").ok());
  }
  auto store = OpenStore();
  StatusOr<std::vector<UploadRecord>> list = store->ListCommittedUploads(1);
  ASSERT_TRUE(list.ok());
  ASSERT_EQ(list->size(), 1u);
  EXPECT_EQ((*list)[0].manifest.robot_id, "robot-1");
  EXPECT_EQ((*list)[0].manifest.num_samples, 700);
  EXPECT_THAT((*list)[0].manifest.embedding, ::testing::ElementsAre(0.5f, -0.25f, 1.0f));
  EXPECT_EQ(store->ReadUploadBlob(1, "robot-1").value(), Blob("robot-1"));
  EXPECT_FALSE(base::PathExists(dir_ + "/uploads/1/robot-1.part"));
  ASSERT_EQ(store->ListRounds()->size(), 1u);
  EXPECT_EQ(store->ListRounds().value()[0].status, RoundStatus::kOpen);
}

TEST_F(StateStoreTest, ReconnectingRobotResumesAtTheDurableOffset) {
  const std::string blob = Blob("r2");
  const UploadManifest m = Manifest(1, "r2", blob);
  {
    auto store = OpenStore();
    ASSERT_TRUE(store->OpenRound(1).ok());
    ASSERT_EQ(store->BeginUpload(m).value(), 0);
    ASSERT_EQ(store->AppendChunk(1, "r2", 0, blob.substr(0, 5000)).value(), 5000);
  }
  auto store = OpenStore();
  ASSERT_EQ(store->BeginUpload(m).value(), 5000);
  StatusOr<int64_t> wrong = store->AppendChunk(1, "r2", 6000, blob.substr(6000, 10));
  EXPECT_EQ(wrong.status().code(), StatusCode::kOutOfRange) << "a gap";
  EXPECT_THAT(std::string(wrong.status().message()), HasSubstr("expected the durable offset 5000"));
  EXPECT_EQ(SendFrom(*store, m, blob, 5000), kBlobBytes);
  ASSERT_TRUE(store->CommitUpload(1, "r2").ok());
  EXPECT_EQ(store->ReadUploadBlob(1, "r2").value(), blob);
}

TEST_F(StateStoreTest, ChunkReSentBelowTheDurableOffsetIsAcknowledgedNotRewritten) {
  // A robot reconnects while its old connection still drains a chunk: the new session
  // re-sends bytes the old one made durable meanwhile (found by tests/reliability C1).
  auto store = OpenStore();
  ASSERT_TRUE(store->OpenRound(1).ok());
  const std::string blob = Blob("r5");
  const UploadManifest m = Manifest(1, "r5", blob);
  ASSERT_TRUE(store->BeginUpload(m).ok());
  ASSERT_EQ(store->AppendChunk(1, "r5", 0, blob.substr(0, 8000)).value(), 8000);
  EXPECT_EQ(store->AppendChunk(1, "r5", 0, std::string(4000, 'x')).value(), 4000)
      << "entirely durable already: acknowledged, not rewritten";
  EXPECT_EQ(store->AppendChunk(1, "r5", 4000, blob.substr(4000, 8000)).value(), 12000)
      << "overlapping: only the new tail is written";
  EXPECT_EQ(SendFrom(*store, m, blob, 12000), kBlobBytes);
  ASSERT_TRUE(store->CommitUpload(1, "r5").ok()) << "the stored bytes are the robot's";
  EXPECT_EQ(store->ReadUploadBlob(1, "r5").value(), blob);
}

TEST_F(StateStoreTest, DuplicateAfterLostAckIsAnsweredAsCommittedAndStoredOnce) {
  auto store = OpenStore();
  ASSERT_TRUE(store->OpenRound(3).ok());
  const std::string blob = Blob("r3");
  const UploadManifest m = Manifest(3, "r3", blob);
  ASSERT_TRUE(store->BeginUpload(m).ok());
  SendFrom(*store, m, blob, 0);
  ASSERT_TRUE(store->CommitUpload(3, "r3").ok());
  EXPECT_EQ(store->BeginUpload(m).value(), kBlobBytes);
  EXPECT_TRUE(store->CommitUpload(3, "r3").ok());
  EXPECT_EQ(store->ListCommittedUploads(3)->size(), 1u);
  const std::string other = Blob("other");
  EXPECT_EQ(store->BeginUpload(Manifest(3, "r3", other)).status().code(),
            StatusCode::kAlreadyExists);
}

TEST_F(StateStoreTest, DiscardedUploadIsGoneAfterReopenAndMayBeSentAgain) {
  const std::string blob = Blob("r4");
  {
    auto store = OpenStore();
    ASSERT_TRUE(store->OpenRound(1).ok());
    const UploadManifest m = Manifest(1, "r4", blob);
    ASSERT_TRUE(store->BeginUpload(m).ok());
    SendFrom(*store, m, blob, 0);
    ASSERT_TRUE(store->CommitUpload(1, "r4").ok());
    ASSERT_TRUE(store->DiscardUpload(1, "r4").ok());
    EXPECT_FALSE(base::PathExists(dir_ + "/uploads/1/r4.blob"));
  }
  auto store = OpenStore();
  EXPECT_TRUE(store->ListCommittedUploads(1)->empty());
  const std::string other = Blob("other");
  EXPECT_EQ(store->BeginUpload(Manifest(1, "r4", other)).value(), 0) << "a new upload starts";
}

TEST_F(StateStoreTest, ShaMismatchIsRejectedAndTheUploadRestarts) {
  auto store = OpenStore();
  ASSERT_TRUE(store->OpenRound(1).ok());
  std::string blob = Blob("r4");
  const UploadManifest m = Manifest(1, "r4", blob);
  ASSERT_TRUE(store->BeginUpload(m).ok());
  blob[123] ^= 1;  // One flipped bit on the way.
  SendFrom(*store, m, blob, 0);
  Status s = store->CommitUpload(1, "r4");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()), HasSubstr("the upload restarts from 0"));
  EXPECT_EQ(store->FindUpload(1, "r4").value()->durable_bytes, 0);
  EXPECT_TRUE(store->ListCommittedUploads(1)->empty());
  // The restart hashes afresh: the right bytes now commit (verified as written).
  blob[123] ^= 1;
  ASSERT_EQ(SendFrom(*store, m, blob, 0), kBlobBytes);
  ASSERT_TRUE(store->CommitUpload(1, "r4").ok());
  EXPECT_EQ(store->ReadUploadBlob(1, "r4").value(), blob);
}

TEST_F(StateStoreTest, NewManifestForAnUncommittedUploadRestartsIt) {
  auto store = OpenStore();
  ASSERT_TRUE(store->OpenRound(1).ok());
  const std::string a = Blob("a"), b = Blob("b", 9000);
  ASSERT_TRUE(store->BeginUpload(Manifest(1, "r5", a)).ok());
  ASSERT_TRUE(store->AppendChunk(1, "r5", 0, a.substr(0, 4096)).ok());
  EXPECT_EQ(store->BeginUpload(Manifest(1, "r5", b)).value(), 0);
  SendFrom(*store, Manifest(1, "r5", b), b, 0);
  ASSERT_TRUE(store->CommitUpload(1, "r5").ok());
  EXPECT_EQ(store->ReadUploadBlob(1, "r5").value(), b);
}

struct BadUpload {
  const char* name;
  UploadManifest manifest;
  StatusCode code;
  const char* message;
};

TEST_F(StateStoreTest, RejectsBadUploadsBeforeTouchingTheDisk) {
  auto store = OpenStore();
  ASSERT_TRUE(store->OpenRound(1).ok());
  ASSERT_TRUE(store->OpenRound(2).ok());
  ASSERT_TRUE(store->SetRoundStatus(2, RoundStatus::kClosed).ok());
  const std::string blob = Blob("x");
  UploadManifest empty = Manifest(1, "r", blob);
  empty.total_bytes = 0;
  const BadUpload cases[] = {
      {"path traversal", Manifest(1, "../evil", blob), StatusCode::kInvalidArgument, "robot id"},
      {"slash", Manifest(1, "a/b", blob), StatusCode::kInvalidArgument, "robot id"},
      {"hidden", Manifest(1, ".hidden", blob), StatusCode::kInvalidArgument, "robot id"},
      {"empty id", Manifest(1, "", blob), StatusCode::kInvalidArgument, "robot id"},
      {"long id", Manifest(1, std::string(65, 'a'), blob), StatusCode::kInvalidArgument,
       "robot id"},
      {"empty blob", empty, StatusCode::kInvalidArgument, "total_bytes 0 must be >= 1"},
      {"closed round", Manifest(2, "r", blob), StatusCode::kFailedPrecondition,
       "round 2: the round is closed"},
      {"unknown round", Manifest(9, "r", blob), StatusCode::kNotFound, "round 9"},
  };
  for (const BadUpload& c : cases) {
    StatusOr<int64_t> r = store->BeginUpload(c.manifest);
    EXPECT_EQ(r.status().code(), c.code) << c.name << ": " << r.status();
    EXPECT_THAT(std::string(r.status().message()), HasSubstr(c.message)) << c.name;
  }
  ASSERT_TRUE(store->BeginUpload(Manifest(1, "r", blob)).ok());
  EXPECT_EQ(store->AppendChunk(1, "r", 0, std::string(kBlobBytes + 1, 'x')).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(store->CommitUpload(1, "r").code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(store->AppendChunk(1, "nobody", 0, "x").status().code(), StatusCode::kNotFound);
}

TEST_F(StateStoreTest, SecondOpenOfADirectoryInUseFails) {
  auto store = OpenStore();
  StatusOr<std::unique_ptr<StateStore>> second = StateStore::Open(dir_);
  EXPECT_EQ(second.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(second.status().message()), HasSubstr("in use"));
}

TEST_F(StateStoreTest, RefusesAnUnknownSchemaVersion) {
  OpenStore().reset();
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir_ + "/state.db").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE meta SET value = '2' WHERE key = 'schema_version'",
                         nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  StatusOr<std::unique_ptr<StateStore>> s = StateStore::Open(dir_);
  EXPECT_EQ(s.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(s.status().message()), HasSubstr("schema version 2"));
}

RoundResult TwoClusters(int64_t round) {
  return {round,
          {{0, Blob("model-0", 3000)}, {1, Blob("model-1", 5000)}},
          {{"r1", 0}, {"r2", 0}, {"r3", 1}, {"r4", std::nullopt}}};
}

TEST_F(StateStoreTest, GenerationRecordsClustersAssignmentsAndModels) {
  {
    auto store = OpenStore();
    ASSERT_TRUE(store->OpenRound(1).ok());
    EXPECT_FALSE(store->LatestGeneration().value().has_value());
    ASSERT_EQ(store->RecordGeneration(TwoClusters(1)).value(), 1);
    EXPECT_EQ(store->RecordGeneration(TwoClusters(1)).status().code(),
              StatusCode::kAlreadyExists);
  }
  auto store = OpenStore();
  std::optional<GenerationInfo> g = store->LatestGeneration().value();
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->round, 1);
  EXPECT_THAT(g->cluster_ids, ::testing::ElementsAre(0, 1));
  ASSERT_EQ(g->assignments.size(), 4u);
  EXPECT_EQ(g->assignments[2].cluster_id, 1);
  EXPECT_FALSE(g->assignments[3].cluster_id.has_value());
  EXPECT_EQ(store->ReadClusterModel(1, 1).value(), Blob("model-1", 5000));
  EXPECT_EQ(store->ListRounds().value()[0].status, RoundStatus::kAggregated);
  EXPECT_EQ(store->ReadClusterModel(1, 7).status().code(), StatusCode::kNotFound);
}

TEST_F(StateStoreTest, GenerationRejectsAssignmentsToMissingClusters) {
  auto store = OpenStore();
  ASSERT_TRUE(store->OpenRound(1).ok());
  RoundResult bad = TwoClusters(1);
  bad.assignments.push_back({"r9", 5});
  Status s = store->RecordGeneration(bad).status();
  EXPECT_THAT(std::string(s.message()), HasSubstr("robot r9 is assigned to cluster 5"));
  bad = TwoClusters(1);
  bad.clusters.push_back({1, "dup"});
  EXPECT_THAT(std::string(store->RecordGeneration(bad).status().message()),
              HasSubstr("cluster id 1 is negative or repeated"));
}

TEST_F(StateStoreTest, RecoveryDropsUnacknowledgedBytesTempFilesAndOrphans) {
  const std::string blob = Blob("r1");
  {
    auto store = OpenStore();
    ASSERT_TRUE(store->OpenRound(1).ok());
    ASSERT_TRUE(store->BeginUpload(Manifest(1, "r1", blob)).ok());
    ASSERT_TRUE(store->AppendChunk(1, "r1", 0, blob.substr(0, 4096)).ok());
  }
  {  // What a crash can leave: written-not-recorded bytes, temp files, an orphan generation.
    std::ofstream part(dir_ + "/uploads/1/r1.part", std::ios::app | std::ios::binary);
    part << std::string(1000, 'z');
    std::ofstream(dir_ + "/uploads/1/r7.part") << "stray";
    fs::create_directories(dir_ + "/generations/5");
    std::ofstream(dir_ + "/generations/5/0.blob") << "half";
    std::ofstream(dir_ + "/generations/5/1.blob.tmp.1.0") << "tmp";
  }
  auto store = OpenStore();
  EXPECT_EQ(fs::file_size(dir_ + "/uploads/1/r1.part"), 4096u);
  EXPECT_FALSE(fs::exists(dir_ + "/uploads/1/r7.part"));
  EXPECT_FALSE(fs::exists(dir_ + "/generations/5"));
  EXPECT_EQ(store->BeginUpload(Manifest(1, "r1", blob)).value(), 4096);
}

}  // namespace
}  // namespace fedec::server
