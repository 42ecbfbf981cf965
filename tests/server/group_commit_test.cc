// GroupCommitter: concurrent steps share a batch (and its syncs), every caller gets its
// own upload's answer, and two steps of one upload never share a batch.
#include "server/group_commit.h"

#include <atomic>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "gtest/gtest.h"

namespace fedec::server {
namespace {

namespace fs = std::filesystem;
using std::chrono::steady_clock;

std::string Blob(int robot, size_t bytes) {
  std::mt19937 rng(static_cast<uint32_t>(robot) + 11);
  std::string out(bytes, '\0');
  for (char& c : out) c = static_cast<char>(rng());
  return out;
}

std::string Robot(int i) { return "robot-" + std::to_string(i); }

// Waits (bounded) until `pred`; false when it never held.
template <typename Pred>
bool WaitFor(Pred pred) {
  const auto deadline = steady_clock::now() + std::chrono::seconds(30);
  while (!pred()) {
    if (steady_clock::now() > deadline) return false;
    std::this_thread::yield();
  }
  return true;
}

class GroupCommitTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "fedec_group_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Opens the store with a hook that holds the first batch's first chunk write until
  // `release` is set, so that the other callers queue behind it.
  void Open() {
    StateStoreOptions options;
    options.crash_hook = [this](std::string_view point) {
      if (point == "chunk_written" && !held_.exchange(true)) {
        ASSERT_TRUE(WaitFor([this] { return release_.load(); }));
      }
    };
    StatusOr<std::unique_ptr<StateStore>> s = StateStore::Open(dir_, std::move(options));
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    store_ = std::move(s).value();
    ASSERT_TRUE(store_->OpenRound(1).ok());
  }

  std::string dir_;
  std::atomic<bool> held_{false};
  std::atomic<bool> release_{false};
  std::unique_ptr<StateStore> store_;
  std::mutex store_mu_;
};

TEST_F(GroupCommitTest, ChunksThatArriveDuringABatchShareTheNextOne) {
  constexpr int kRobots = 12;
  Open();
  std::vector<std::string> blobs;
  for (int i = 0; i < kRobots; ++i) {
    blobs.push_back(Blob(i, 4096 + i));
    const UploadManifest m{1, Robot(i), {0.1f}, 500, static_cast<int64_t>(blobs[i].size()),
                           proto::Sha256Of(blobs[i])};
    ASSERT_TRUE(store_->BeginUpload(m).ok());
  }
  GroupCommitter committer(store_.get(), &store_mu_);
  const StateStore::SyncCounts before = store_->sync_counts();
  std::vector<StatusOr<int64_t>> results(kRobots, int64_t{-1});
  std::vector<std::thread> threads;
  const std::vector<std::string> ids = [] {
    std::vector<std::string> v;
    for (int i = 0; i < kRobots; ++i) v.push_back(Robot(i));
    return v;
  }();
  threads.emplace_back([&] { results[0] = committer.Append(1, ids[0], 0, blobs[0]); });
  ASSERT_TRUE(WaitFor([&] { return held_.load(); }));  // Robot 0's batch is running.
  for (int i = 1; i < kRobots; ++i) {
    threads.emplace_back([&, i] { results[i] = committer.Append(1, ids[i], 0, blobs[i]); });
  }
  ASSERT_TRUE(WaitFor([&] { return committer.pending() == kRobots - 1; }));
  for (int i = 0; i < kRobots; ++i) {
    EXPECT_EQ(*results[i], -1) << "no answer before its batch is durable";
  }
  release_ = true;
  for (std::thread& t : threads) t.join();
  for (int i = 0; i < kRobots; ++i) {
    ASSERT_TRUE(results[i].ok()) << results[i].status().ToString();
    EXPECT_EQ(*results[i], static_cast<int64_t>(blobs[i].size()));
  }
  const GroupCommitStats stats = committer.stats();
  EXPECT_EQ(stats.batches, 2u);
  EXPECT_EQ(stats.operations, static_cast<uint64_t>(kRobots));
  EXPECT_EQ(stats.max_batch, static_cast<uint64_t>(kRobots - 1));
  const StateStore::SyncCounts after = store_->sync_counts();
  EXPECT_EQ(after.sqlite_commits - before.sqlite_commits, 2u) << "one WAL commit per batch";
  EXPECT_EQ(after.file_syncs - before.file_syncs, static_cast<uint64_t>(kRobots));
  for (int i = 0; i < kRobots; ++i) {
    StatusOr<std::optional<UploadRecord>> r = store_->FindUpload(1, ids[i]);
    ASSERT_TRUE(r.ok() && r->has_value());
    EXPECT_EQ((*r)->durable_bytes, static_cast<int64_t>(blobs[i].size()));
  }
}

TEST_F(GroupCommitTest, TwoStepsOfOneUploadQueuedTogetherRunInSeparateBatchesInOrder) {
  Open();
  const std::string blob0 = Blob(0, 3000), blob = Blob(3, 8000);
  const std::string r0 = Robot(0), r3 = Robot(3);
  ASSERT_TRUE(store_->BeginUpload({1, r0, {0.1f}, 500, 3000, proto::Sha256Of(blob0)}).ok());
  ASSERT_TRUE(store_->BeginUpload({1, r3, {0.1f}, 500, 8000, proto::Sha256Of(blob)}).ok());
  GroupCommitter committer(store_.get(), &store_mu_);
  StatusOr<int64_t> held = int64_t{-1}, first = int64_t{-1}, second = int64_t{-1};
  std::thread t0([&] { held = committer.Append(1, r0, 0, blob0); });
  ASSERT_TRUE(WaitFor([&] { return held_.load(); }));
  // Robot 3's two chunks queue behind that batch, the second one's offset past what is
  // durable until the first one is: together in one batch it would be refused.
  std::thread t1([&] { first = committer.Append(1, r3, 0, std::string_view(blob).substr(0, 5000)); });
  ASSERT_TRUE(WaitFor([&] { return committer.pending() == 1; }));
  std::thread t2([&] { second = committer.Append(1, r3, 5000, std::string_view(blob).substr(5000)); });
  ASSERT_TRUE(WaitFor([&] { return committer.pending() == 2; }));
  release_ = true;
  t0.join();
  t1.join();
  t2.join();
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  ASSERT_TRUE(second.ok()) << second.status().ToString();
  EXPECT_EQ(*first, 5000);
  EXPECT_EQ(*second, 8000);
  EXPECT_EQ(committer.stats().batches, 3u);
  EXPECT_TRUE(committer.Commit(1, r3).ok());
  StatusOr<std::string> read = store_->ReadUploadBlob(1, r3);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(*read, blob);
}

}  // namespace
}  // namespace fedec::server
