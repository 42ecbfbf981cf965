// The group-commit forms of the state store: the same results as the single calls, one
// SQLite commit per step of a batch, and one upload's trouble kept out of the others'.
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "server/state_store.h"

namespace fedec::server {
namespace {

namespace fs = std::filesystem;

class StateStoreBatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "fedec_batch_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    StatusOr<std::unique_ptr<StateStore>> s = StateStore::Open(dir_);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    store_ = std::move(s).value();
    ASSERT_TRUE(store_->OpenRound(1).ok());
  }
  void TearDown() override {
    store_.reset();
    fs::remove_all(dir_);
  }
  std::string dir_;
  std::unique_ptr<StateStore> store_;
};

std::string Blob(int robot, size_t bytes) {
  std::mt19937 rng(static_cast<uint32_t>(robot) + 7);
  std::string out(bytes, '\0');
  for (char& c : out) c = static_cast<char>(rng());
  return out;
}

std::string Robot(int i) { return "robot-" + std::to_string(i); }

UploadManifest Manifest(int robot, const std::string& blob) {
  return {1, Robot(robot), {0.5f, 0.25f}, 600, static_cast<int64_t>(blob.size()),
          proto::Sha256Of(blob)};
}

TEST_F(StateStoreBatchTest, BatchOfUploadsSharesOneSqliteCommitPerStep) {
  constexpr int kRobots = 8;
  std::vector<std::string> blobs, ids;
  std::vector<UploadManifest> manifests;
  for (int i = 0; i < kRobots; ++i) {
    blobs.push_back(Blob(i, 3000 + 10 * i));
    ids.push_back(Robot(i));
    manifests.push_back(Manifest(i, blobs.back()));
  }
  const StateStore::SyncCounts before = store_->sync_counts();
  for (const StatusOr<int64_t>& r : store_->BeginUploads(manifests)) {
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ(*r, 0);
  }
  std::vector<StateStore::ChunkWrite> chunks;
  for (int i = 0; i < kRobots; ++i) chunks.push_back({1, ids[i], 0, blobs[i]});
  std::vector<StatusOr<int64_t>> ends = store_->AppendChunks(chunks);
  for (int i = 0; i < kRobots; ++i) {
    ASSERT_TRUE(ends[i].ok()) << ends[i].status().ToString();
    EXPECT_EQ(*ends[i], static_cast<int64_t>(blobs[i].size()));
  }
  std::vector<StateStore::UploadKey> keys;
  for (int i = 0; i < kRobots; ++i) keys.push_back({1, ids[i]});
  for (const Status& s : store_->CommitUploads(keys)) ASSERT_TRUE(s.ok()) << s.ToString();
  const StateStore::SyncCounts after = store_->sync_counts();
  // Three steps, one transaction each, however many robots.
  EXPECT_EQ(after.sqlite_commits - before.sqlite_commits, 3u);
  // One fdatasync per empty .part and per chunk; the directory once per step that named
  // files (the new round directory's parent too).
  EXPECT_EQ(after.file_syncs - before.file_syncs, 2u * kRobots);
  EXPECT_EQ(after.directory_syncs - before.directory_syncs, 3u);
  for (int i = 0; i < kRobots; ++i) {
    StatusOr<std::string> read = store_->ReadUploadBlob(1, ids[i]);
    ASSERT_TRUE(read.ok()) << read.status().ToString();
    EXPECT_EQ(*read, blobs[i]);
  }
}

TEST_F(StateStoreBatchTest, BadChunkOrChecksumInABatchLeavesTheOthersCommitted) {
  const std::string good = Blob(1, 5000), bad = Blob(2, 5000);
  std::vector<UploadManifest> manifests = {Manifest(1, good), Manifest(2, bad)};
  store_->BeginUploads(manifests);
  const std::string other = Blob(3, 5000);  // Robot 2 sends other bytes than it declared.
  const std::string r1 = Robot(1), r2 = Robot(2), r9 = Robot(9);
  std::vector<StateStore::ChunkWrite> chunks = {
      {1, r1, 0, good}, {1, r2, 0, other}, {1, r9, 0, good}};  // r9 never began.
  std::vector<StatusOr<int64_t>> ends = store_->AppendChunks(chunks);
  EXPECT_TRUE(ends[0].ok());
  EXPECT_TRUE(ends[1].ok());
  EXPECT_EQ(ends[2].status().code(), StatusCode::kNotFound);
  std::vector<StateStore::UploadKey> keys = {{1, r1}, {1, r2}};
  std::vector<Status> commits = store_->CommitUploads(keys);
  EXPECT_TRUE(commits[0].ok()) << commits[0].ToString();
  EXPECT_EQ(commits[1].code(), StatusCode::kInvalidArgument);
  StatusOr<std::optional<UploadRecord>> r = store_->FindUpload(1, r1);
  ASSERT_TRUE(r.ok() && r->has_value());
  EXPECT_TRUE((*r)->committed);
  r = store_->FindUpload(1, r2);
  ASSERT_TRUE(r.ok() && r->has_value());
  EXPECT_FALSE((*r)->committed);
  EXPECT_EQ((*r)->durable_bytes, 0) << "a checksum mismatch restarts the upload";
}

TEST_F(StateStoreBatchTest, ResumedAndRetransmittedChunksGetTheSingleCallsAnswers) {
  const std::string blob = Blob(4, 9000);
  ASSERT_TRUE(store_->BeginUpload(Manifest(4, blob)).ok());
  const std::string id = Robot(4);
  ASSERT_TRUE(store_->AppendChunk(1, id, 0, std::string_view(blob).substr(0, 4000)).ok());
  // The same manifest again resumes at the durable offset; a chunk wholly below it is
  // acknowledged at once; one past it is refused.
  std::vector<UploadManifest> again = {Manifest(4, blob)};
  EXPECT_EQ(*store_->BeginUploads(again)[0], 4000);
  std::vector<StateStore::ChunkWrite> chunks = {{1, id, 1000, std::string_view(blob).substr(1000, 2000)}};
  EXPECT_EQ(*store_->AppendChunks(chunks)[0], 3000);
  chunks = {{1, id, 5000, std::string_view(blob).substr(5000, 10)}};
  EXPECT_EQ(store_->AppendChunks(chunks)[0].status().code(), StatusCode::kOutOfRange);
}

TEST_F(StateStoreBatchTest, CommitIsRefusedOnceTheRoundIsClosed) {
  const std::string blob = Blob(5, 2000);
  ASSERT_TRUE(store_->BeginUpload(Manifest(5, blob)).ok());
  ASSERT_TRUE(store_->AppendChunk(1, Robot(5), 0, blob).ok());
  ASSERT_TRUE(store_->SetRoundStatus(1, RoundStatus::kClosed).ok());
  Status s = store_->CommitUpload(1, Robot(5));
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition) << s.ToString();
  EXPECT_NE(s.message().find("closed"), std::string::npos) << s.ToString();
}

}  // namespace
}  // namespace fedec::server
