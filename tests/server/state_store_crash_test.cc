// Crash safety of the StateStore (RELIABILITY.md C2): a child process runs a round of
// uploads and records its generation, and is SIGKILLed either exactly at a named point
// of the durability protocol (via the crash hook) or right after its k-th acknowledgement.
// The parent then reopens the state and checks: every acknowledged chunk and commit is
// present and verified, no unacknowledged byte or temp file survives, a generation is
// either complete or absent, and the interrupted uploads resume and complete.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "common/base/files.h"
#include "gtest/gtest.h"
#include "server/state_store.h"

namespace fedec::server {
namespace {

namespace fs = std::filesystem;

constexpr int kRobots = 5;
constexpr int64_t kBlobBytes = 12000;
constexpr int64_t kChunkBytes = 4000;

std::string Robot(int i) { return "robot-" + std::to_string(i); }

std::string Blob(int robot) {
  std::mt19937 rng(1000 + robot);
  std::string out(static_cast<size_t>(kBlobBytes), '\0');
  for (char& c : out) c = static_cast<char>(rng());
  return out;
}

UploadManifest Manifest(int robot) {
  const std::string blob = Blob(robot);
  return {1, Robot(robot), std::vector<float>(8, 0.1f * robot), 500 + robot, kBlobBytes,
          proto::Sha256Of(blob)};
}

RoundResult Result() {
  RoundResult r{1, {{0, std::string(3000, 'a')}, {1, std::string(4000, 'b')}}, {}};
  for (int i = 0; i < kRobots; ++i) r.assignments.push_back({Robot(i), i % 2});
  return r;
}

// The child: uploads every robot's blob in chunks, reporting each acknowledgement on
// `ack_fd` ("A <robot> <offset>", "C <robot>", "G"), then records the generation. After
// each acknowledgement it waits for one byte on `go_fd`, so that a parent that kills it
// after the k-th one kills it there, before it does any more work (without the lockstep a
// fast child could finish the round before the signal lands).
[[noreturn]] void ChildWorkload(const std::string& dir, int ack_fd, int go_fd,
                                StateStoreOptions options) {
  auto ack = [ack_fd, go_fd](const std::string& line) {
    const std::string l = line + "\n";
    if (::write(ack_fd, l.data(), l.size()) != static_cast<ssize_t>(l.size())) _exit(3);
    char go = 0;
    if (::read(go_fd, &go, 1) != 1) _exit(3);
  };
  StatusOr<std::unique_ptr<StateStore>> opened = StateStore::Open(dir, std::move(options));
  if (!opened.ok()) _exit(2);
  StateStore& store = **opened;
  if (!store.OpenRound(1).ok()) _exit(2);
  for (int i = 0; i < kRobots; ++i) {
    const std::string blob = Blob(i);
    StatusOr<int64_t> offset = store.BeginUpload(Manifest(i));
    if (!offset.ok()) _exit(2);
    while (*offset < kBlobBytes) {
      offset = store.AppendChunk(1, Robot(i), *offset,
                                 std::string_view(blob).substr(*offset, kChunkBytes));
      if (!offset.ok()) _exit(2);
      ack("A " + Robot(i) + " " + std::to_string(*offset));
    }
    if (!store.CommitUpload(1, Robot(i)).ok()) _exit(2);
    ack("C " + Robot(i));
  }
  if (!store.SetRoundStatus(1, RoundStatus::kClosed).ok()) _exit(2);
  if (!store.RecordGeneration(Result()).ok()) _exit(2);
  ack("G");
  _exit(0);
}

struct Acks {
  std::map<std::string, int64_t> offsets;
  std::set<std::string> committed;
  bool generation = false;
  bool killed = false;  // The child died of SIGKILL (not of a failure of its own).
};

// Forks the child; kills it after `kill_after_acks` acknowledgements (if >= 0).
Acks RunChild(const std::string& dir, StateStoreOptions options, int kill_after_acks) {
  int fds[2], go[2];
  CHECK(::pipe(fds) == 0);
  CHECK(::pipe(go) == 0);
  // A child killed at a crash point closes its end of `go` while we may still write.
  ::signal(SIGPIPE, SIG_IGN);
  const pid_t pid = ::fork();
  CHECK(pid >= 0);
  if (pid == 0) {
    ::close(fds[0]);
    ::close(go[1]);
    ChildWorkload(dir, fds[1], go[0], std::move(options));
  }
  ::close(fds[1]);
  ::close(go[0]);
  Acks acks;
  FILE* in = ::fdopen(fds[0], "r");
  char line[256];
  int count = 0;
  while (std::fgets(line, sizeof(line), in)) {
    std::istringstream s(line);
    std::string kind, robot;
    int64_t offset = 0;
    s >> kind >> robot >> offset;
    if (kind == "A") acks.offsets[robot] = offset;
    if (kind == "C") acks.committed.insert(robot);
    if (kind == "G") acks.generation = true;
    if (++count == kill_after_acks) {
      ::kill(pid, SIGKILL);
    } else {
      const char byte = 1;
      (void)!::write(go[1], &byte, 1);  // EPIPE once the child is gone is fine.
    }
  }
  std::fclose(in);
  ::close(go[1]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  acks.killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
  return acks;
}

void ExpectNoTempFiles(const std::string& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
}

// The invariants after a crash, then completion of the interrupted round.
void CheckRecovered(const std::string& dir, const Acks& acks, const std::string& trial) {
  SCOPED_TRACE(trial);
  StatusOr<std::unique_ptr<StateStore>> opened = StateStore::Open(dir);
  ASSERT_TRUE(opened.ok()) << opened.status();
  StateStore& store = **opened;
  ExpectNoTempFiles(dir);
  for (int i = 0; i < kRobots; ++i) {
    StatusOr<std::optional<UploadRecord>> r = store.FindUpload(1, Robot(i));
    ASSERT_TRUE(r.ok());
    if (acks.committed.count(Robot(i))) {
      ASSERT_TRUE(r->has_value() && (*r)->committed) << Robot(i) << " commit was ACKed";
      EXPECT_EQ(store.ReadUploadBlob(1, Robot(i)).value(), Blob(i));
      continue;
    }
    const auto acked = acks.offsets.find(Robot(i));
    if (acked == acks.offsets.end()) continue;
    ASSERT_TRUE(r->has_value()) << Robot(i);
    EXPECT_GE((*r)->durable_bytes, acked->second) << Robot(i) << ": ACKed bytes lost";
    if (!(*r)->committed) {  // The file holds exactly the durable prefix, and it is right.
      const std::string part = dir + "/uploads/1/" + Robot(i) + ".part";
      StatusOr<std::string> bytes = base::ReadFile(part);
      ASSERT_TRUE(bytes.ok());
      EXPECT_EQ(bytes->size(), static_cast<size_t>((*r)->durable_bytes)) << part;
      EXPECT_TRUE(*bytes == Blob(i).substr(0, bytes->size())) << part << " content differs";
    }
  }
  std::optional<GenerationInfo> g = store.LatestGeneration().value();
  if (acks.generation) {
    ASSERT_TRUE(g.has_value()) << "the generation was ACKed";
  }
  const RoundStatus status = store.ListRounds().value()[0].status;
  EXPECT_EQ(g.has_value(), status == RoundStatus::kAggregated);
  if (g) {  // Never a mix: all of it or nothing.
    EXPECT_EQ(g->cluster_ids.size(), 2u);
    EXPECT_EQ(g->assignments.size(), static_cast<size_t>(kRobots));
    EXPECT_EQ(store.ReadClusterModel(g->generation, 1).value(), std::string(4000, 'b'));
    return;
  }
  // Finish the round as the restarted robots and server would.
  if (status == RoundStatus::kClosed) {  // Reopened for the test's resumed uploads.
    ASSERT_TRUE(store.SetRoundStatus(1, RoundStatus::kOpen).ok());
  }
  for (int i = 0; i < kRobots; ++i) {
    StatusOr<int64_t> offset = store.BeginUpload(Manifest(i));
    ASSERT_TRUE(offset.ok()) << offset.status();
    const std::string blob = Blob(i);
    while (*offset < kBlobBytes) {
      offset = store.AppendChunk(1, Robot(i), *offset,
                                 std::string_view(blob).substr(*offset, kChunkBytes));
      ASSERT_TRUE(offset.ok()) << offset.status();
    }
    ASSERT_TRUE(store.CommitUpload(1, Robot(i)).ok());
  }
  EXPECT_EQ(store.ListCommittedUploads(1)->size(), static_cast<size_t>(kRobots));
  ASSERT_TRUE(store.RecordGeneration(Result()).ok());
}

class StateStoreCrashTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "fedec_crash_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
};

// A hook that SIGKILLs the process at the n-th time it passes `point`.
StateStoreOptions KillAt(std::string point, int nth) {
  auto seen = std::make_shared<int>(0);
  StateStoreOptions options;
  options.crash_hook = [point, nth, seen](std::string_view at) {
    if (at == point && ++*seen == nth) ::raise(SIGKILL);
  };
  return options;
}

TEST_F(StateStoreCrashTest, KillAtEachDurabilityPointLosesNothingAcknowledged) {
  const std::pair<const char*, int> points[] = {
      {"chunk_written", 1},        {"chunk_written", 5},        {"chunk_written", 14},
      {"chunk_synced", 2},         {"chunk_synced", 9},         {"upload_renamed", 1},
      {"upload_renamed", 4},       {"generation_blob_written", 1},
      {"generation_blob_written", 2}, {"generation_blobs_done", 1},
  };
  for (const auto& [point, nth] : points) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const Acks acks = RunChild(dir_, KillAt(point, nth), -1);
    EXPECT_TRUE(acks.killed) << point << " " << nth << ": the child was not killed there";
    EXPECT_FALSE(acks.generation) << point << " " << nth;
    CheckRecovered(dir_, acks, std::string(point) + " #" + std::to_string(nth));
  }
}

TEST_F(StateStoreCrashTest, KillAfterRandomAcknowledgementsLosesNothingAcknowledged) {
  std::mt19937 rng(11);
  // Acks per run: 3 chunks + 1 commit per robot, then the generation: 21.
  std::uniform_int_distribution<int> when(1, kRobots * 4 + 1);
  for (int trial = 0; trial < 8; ++trial) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const int k = when(rng);
    const Acks acks = RunChild(dir_, {}, k);
    EXPECT_TRUE(acks.killed || k == kRobots * 4 + 1) << "after ack " << k;
    CheckRecovered(dir_, acks, "killed after ack " + std::to_string(k));
  }
}

}  // namespace
}  // namespace fedec::server
