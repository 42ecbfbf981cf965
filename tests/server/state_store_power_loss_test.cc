// Power-loss simulation of the StateStore (RELIABILITY.md C3, SQLite's test6 idea): a
// round of uploads, a discard, a generation, a restart that has to repair a .part, and a
// second round run once on real files while the PowerLossSimulator keeps the image a
// power cut would leave before every fsync (the store's own syncs through its
// SyncObserver seam, SQLite's through SyncReportingVfs). Recovery then runs on every
// image, and the invariant must hold at each: the store opens; every acknowledged chunk
// prefix and commit is there with the right bytes; a discarded upload stays gone; the
// latest generation is the last one acknowledged (or the one being recorded), whole,
// never a mix; no temporary file survives; every unfinished upload resumes and commits.
// First, the simulator's own model is checked on plain files and on SQLite.
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "common/base/files.h"
#include "fmt/format.h"
#include "gtest/gtest.h"
#include "server/state_store.h"
#include "tests/server/power_loss_sim.h"
#include "tests/server/power_loss_vfs.h"

namespace fedec::server {
namespace {

namespace fs = std::filesystem;
using testing::PowerLossSimulator;
using testing::SyncReportingVfs;

// A fresh directory on tmpfs when there is one (inode numbers are not reused there, and
// the thousands of fsyncs cost nothing), removed at the end.
class ScratchDir {
 public:
  ScratchDir() {
    const std::string base = fs::is_directory("/dev/shm") ? "/dev/shm" : fs::temp_directory_path().string();
    std::string tmpl = base + "/fedec_power_loss_XXXXXX";
    CHECK(::mkdtemp(tmpl.data()) != nullptr);
    path_ = tmpl;
  }
  ~ScratchDir() { fs::remove_all(path_); }
  const std::string& path() const { return path_; }
  std::string Sub(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

void WriteUnsynced(const std::string& path, const std::string& data) {
  FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::fwrite(data.data(), 1, data.size(), f);
  std::fclose(f);
}

std::optional<std::string> FileIn(const std::string& path) {
  StatusOr<std::string> s = base::ReadFile(path);
  if (!s.ok()) return std::nullopt;
  return *s;
}

// ---- The simulator's model ----

TEST(PowerLossSimulator, DropsDataWrittenAfterTheLastFileSync) {
  ScratchDir dir;
  const std::string root = dir.Sub("root");
  ASSERT_TRUE(base::MakeDirectories(root).ok());
  PowerLossSimulator sim(root, nullptr);
  WriteUnsynced(root + "/f", "first");
  sim.FileSynced(root + "/f");
  sim.DirectorySynced(root);
  WriteUnsynced(root + "/f", "second, never synced");
  sim.Capture("end");
  ASSERT_TRUE(sim.Materialize(sim.images().back(), dir.Sub("image")).ok());
  EXPECT_EQ(FileIn(dir.Sub("image/f")), "first");
}

TEST(PowerLossSimulator, LosesASyncedFileWhoseNameWasNeverSynced) {
  ScratchDir dir;
  const std::string root = dir.Sub("root");
  ASSERT_TRUE(base::MakeDirectories(root + "/sub").ok());
  PowerLossSimulator sim(root, nullptr);
  sim.DirectorySynced(root);
  WriteUnsynced(root + "/sub/f", "data");
  sim.FileSynced(root + "/sub/f");  // Data durable, the name in sub/ is not.
  sim.Capture("end");
  ASSERT_TRUE(sim.Materialize(sim.images().back(), dir.Sub("image")).ok());
  EXPECT_TRUE(fs::is_directory(dir.Sub("image/sub")));
  EXPECT_FALSE(fs::exists(dir.Sub("image/sub/f")));
}

TEST(PowerLossSimulator, KeepsTheOldNameOfARenameNotFollowedByADirectorySync) {
  ScratchDir dir;
  const std::string root = dir.Sub("root");
  ASSERT_TRUE(base::MakeDirectories(root).ok());
  PowerLossSimulator sim(root, nullptr);
  WriteUnsynced(root + "/a.part", "blob");
  sim.FileSynced(root + "/a.part");
  sim.DirectorySynced(root);
  ASSERT_EQ(::rename((root + "/a.part").c_str(), (root + "/a.blob").c_str()), 0);
  sim.Capture("renamed, directory not synced");
  sim.DirectorySynced(root);
  sim.Capture("directory synced");
  ASSERT_TRUE(sim.Materialize(sim.images()[sim.images().size() - 3], dir.Sub("before")).ok());
  ASSERT_TRUE(sim.Materialize(sim.images().back(), dir.Sub("after")).ok());
  EXPECT_EQ(FileIn(dir.Sub("before/a.part")), "blob");
  EXPECT_FALSE(fs::exists(dir.Sub("before/a.blob")));
  EXPECT_EQ(FileIn(dir.Sub("after/a.blob")), "blob");
  EXPECT_FALSE(fs::exists(dir.Sub("after/a.part")));
}

// Counts rows of t in the database at `path` (opened with the plain default VFS).
int64_t CountRows(const std::string& path) {
  sqlite3* db = nullptr;
  int64_t rows = -1;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, "SELECT COUNT(*) FROM t", -1, &st, nullptr) == SQLITE_OK &&
        sqlite3_step(st) == SQLITE_ROW) {
      rows = sqlite3_column_int64(st, 0);
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return rows;
}

// SQLite through the reporting VFS: with synchronous=FULL each committed row survives the
// cut that follows its commit; with synchronous=OFF (no fsync at all) nothing does. The
// second half shows the simulator really drops what SQLite did not sync.
int64_t RowsAfterPowerCut(const char* synchronous) {
  ScratchDir dir;
  const std::string root = dir.Sub("root");
  CHECK(base::MakeDirectories(root).ok());
  PowerLossSimulator sim(root, nullptr);
  {
    SyncReportingVfs vfs(&sim);
    sqlite3* db = nullptr;
    CHECK(sqlite3_open_v2((root + "/db").c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE,
                          nullptr) == SQLITE_OK);
    const std::string sql = fmt::format(
        "PRAGMA journal_mode=WAL; PRAGMA synchronous={}; CREATE TABLE t(x);"
        "INSERT INTO t VALUES(1); INSERT INTO t VALUES(2);", synchronous);
    CHECK(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr) == SQLITE_OK);
    sim.Capture("after two commits, connection open");
    sqlite3_close(db);
  }
  CHECK(sim.Materialize(sim.images().back(), dir.Sub("image")).ok());
  return fs::exists(dir.Sub("image/db")) ? CountRows(dir.Sub("image/db")) : -1;
}

TEST(PowerLossSimulator, SeesSqliteSyncsThroughTheReportingVfs) {
  EXPECT_EQ(RowsAfterPowerCut("FULL"), 2);
  EXPECT_NE(RowsAfterPowerCut("OFF"), 2);
}

// ---- The StateStore under power loss ----

constexpr int64_t kBlobBytes = 7000;
constexpr int64_t kChunkBytes = 2500;

std::string Robot(int i) { return "robot-" + std::to_string(i); }

std::string Blob(int64_t round, int robot) {
  std::mt19937 rng(static_cast<uint32_t>(round * 100 + robot));
  std::string out(static_cast<size_t>(kBlobBytes), '\0');
  for (char& c : out) c = static_cast<char>(rng());
  return out;
}

UploadManifest Manifest(int64_t round, int robot) {
  return {round, Robot(robot), std::vector<float>(8, 0.1f * robot), 100 + robot, kBlobBytes,
          proto::Sha256Of(Blob(round, robot))};
}

RoundResult Result(int64_t round) {
  RoundResult r{round, {{0, std::string(3000, 'a' + round)}, {1, std::string(4500, 'k' + round)}},
                {}};
  for (int i = 0; i < 4; ++i) r.assignments.push_back({Robot(i), i % 2});
  r.assignments.push_back({Robot(4), std::nullopt});
  return r;
}

// What the workload was told, in order. A power cut owes the first `acks` of them.
struct Ack {
  enum Kind {
    kRound,
    kPrefix,
    kCommit,
    kDiscardStarted,  // Not an acknowledgement: from here the upload may be gone.
    kDiscard,
    kGenerationStarted,  // Likewise: from here the new generation may exist.
    kGeneration
  } kind;
  int64_t round = 0;
  int robot = 0;
  int64_t offset = 0;  // kPrefix: the acknowledged end; kGeneration: the generation id.
};

using UploadKey = std::pair<int64_t, int>;

// The owed state after the first n acknowledgements.
struct Owed {
  std::set<int64_t> rounds;
  std::map<UploadKey, int64_t> prefix;  // Acknowledged bytes of each live upload.
  std::set<UploadKey> committed, discarding, discarded;
  std::optional<std::pair<int64_t, int64_t>> generation;  // (id, round) acknowledged.
  std::optional<int64_t> generation_started;             // Round being recorded.
};

Owed OwedAfter(const std::vector<Ack>& acks, int64_t n) {
  Owed o;
  for (int64_t i = 0; i < n; ++i) {
    const Ack& a = acks[static_cast<size_t>(i)];
    const UploadKey key{a.round, a.robot};
    switch (a.kind) {
      case Ack::kRound: o.rounds.insert(a.round); break;
      case Ack::kPrefix: o.prefix[key] = a.offset; o.discarded.erase(key); break;
      case Ack::kCommit: o.committed.insert(key); break;
      case Ack::kDiscardStarted: o.discarding.insert(key); break;
      case Ack::kDiscard:
        o.prefix.erase(key), o.committed.erase(key), o.discarding.erase(key);
        o.discarded.insert(key);
        break;
      case Ack::kGenerationStarted: o.generation_started = a.round; break;
      case Ack::kGeneration:
        o.generation = {{a.offset, a.round}};
        o.generation_started.reset();
        break;
    }
  }
  return o;
}

// Runs the workload on `dir` with the simulator watching; fills `acks`.
void RunWorkload(const std::string& dir, PowerLossSimulator& sim, std::vector<Ack>& acks) {
  StateStoreOptions options;
  options.sync_observer = &sim;
  auto store = StateStore::Open(dir, options);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  auto upload = [&](StateStore& s, int64_t round, int robot, int64_t stop_at) {
    const std::string blob = Blob(round, robot);
    StatusOr<int64_t> offset = s.BeginUpload(Manifest(round, robot));
    ASSERT_TRUE(offset.ok()) << offset.status().ToString();
    while (*offset < stop_at) {
      offset = s.AppendChunk(round, Robot(robot), *offset,
                             std::string_view(blob).substr(static_cast<size_t>(*offset), kChunkBytes));
      ASSERT_TRUE(offset.ok()) << offset.status().ToString();
      acks.push_back({Ack::kPrefix, round, robot, *offset});
    }
    if (stop_at < kBlobBytes) return;
    ASSERT_TRUE(s.CommitUpload(round, Robot(robot)).ok());
    acks.push_back({Ack::kCommit, round, robot});
  };
  auto generation = [&](StateStore& s, int64_t round) {
    acks.push_back({Ack::kGenerationStarted, round});
    StatusOr<int64_t> id = s.RecordGeneration(Result(round));
    ASSERT_TRUE(id.ok()) << id.status().ToString();
    acks.push_back({Ack::kGeneration, round, 0, *id});
  };
  ASSERT_TRUE((*store)->OpenRound(1).ok());
  acks.push_back({Ack::kRound, 1});
  for (int robot = 0; robot < 4; ++robot) upload(**store, 1, robot, kBlobBytes);
  upload(**store, 1, 4, kChunkBytes);  // Left half done.
  acks.push_back({Ack::kDiscardStarted, 1, 2});
  ASSERT_TRUE((*store)->DiscardUpload(1, Robot(2)).ok());  // Refused by validation.
  acks.push_back({Ack::kDiscard, 1, 2});
  generation(**store, 1);
  ASSERT_TRUE((*store)->OpenRound(2).ok());
  acks.push_back({Ack::kRound, 2});
  upload(**store, 2, 0, kBlobBytes);
  upload(**store, 2, 1, 2 * kChunkBytes);
  store->reset();
  // A chunk written and fsynced whose durable_bytes update never committed: the restart
  // must truncate it (its syncs are power-cut points too).
  const std::string part = fmt::format("{}/uploads/2/{}.part", dir, Robot(1));
  {
    FILE* f = std::fopen(part.c_str(), "ab");
    ASSERT_NE(f, nullptr);
    std::fputs("bytes past the durable offset", f);
    std::fclose(f);
    sim.FileSynced(part);
  }
  store = StateStore::Open(dir, options);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  upload(**store, 2, 2, kBlobBytes);
  generation(**store, 2);
  sim.Capture("end");
}

// Checks the invariant on the store recovered from one image; returns what failed.
std::vector<std::string> CheckRecovered(const std::string& dir, const Owed& owed) {
  std::vector<std::string> bad;
  auto fail = [&bad](std::string what) { bad.push_back(std::move(what)); };
  auto opened = StateStore::Open(dir);
  if (!opened.ok()) return {"open: " + opened.status().ToString()};
  StateStore& store = **opened;
  StatusOr<std::vector<RoundInfo>> listed = store.ListRounds();
  if (!listed.ok()) return {"listing rounds: " + listed.status().ToString()};
  std::set<int64_t> rounds;
  for (const RoundInfo& r : *listed) rounds.insert(r.round);
  for (int64_t r : owed.rounds) {
    if (!rounds.count(r)) fail(fmt::format("round {} lost", r));
  }
  for (int64_t round = 1; round <= 2; ++round) {
    for (int robot = 0; robot < 5; ++robot) {
      const UploadKey key{round, robot};
      const std::string blob = Blob(round, robot);
      const auto found = store.FindUpload(round, Robot(robot)).value();
      const std::string name = fmt::format("round {} {}", round, Robot(robot));
      if (owed.discarded.count(key) && found) fail(name + ": discarded, but back");
      if (!found) {
        if (owed.prefix.count(key) && !owed.discarding.count(key)) {
          fail(name + ": acknowledged upload lost");
        }
        continue;
      }
      if (found->committed) {
        StatusOr<std::string> stored = store.ReadUploadBlob(round, Robot(robot));
        if (!stored.ok() || *stored != blob) fail(name + ": committed blob wrong or unreadable");
        continue;
      }
      if (owed.committed.count(key)) fail(name + ": acknowledged commit lost");
      const auto owed_prefix = owed.prefix.find(key);
      if (owed_prefix != owed.prefix.end() && found->durable_bytes < owed_prefix->second) {
        fail(fmt::format("{}: {} bytes durable, {} acknowledged", name, found->durable_bytes,
                         owed_prefix->second));
      }
      const auto part = FileIn(fmt::format("{}/uploads/{}/{}.part", dir, round, Robot(robot)));
      if (!part || static_cast<int64_t>(part->size()) != found->durable_bytes ||
          *part != blob.substr(0, part->size())) {
        fail(name + ": .part is not the durable prefix of the blob");
      }
    }
  }
  const auto latest = store.LatestGeneration().value();
  const std::optional<int64_t> owed_round =
      owed.generation ? std::optional<int64_t>(owed.generation->second) : std::nullopt;
  if (owed_round && (!latest || latest->round < *owed_round)) fail("acknowledged generation lost");
  if (latest) {
    const bool allowed = latest->round == owed_round ||
                         (owed.generation_started && latest->round == *owed.generation_started);
    if (!allowed) fail(fmt::format("generation of round {} was never recorded", latest->round));
    const RoundResult want = Result(latest->round);
    if (latest->cluster_ids != std::vector<int>{0, 1}) fail("generation clusters are a mix");
    for (const RoundResult::Cluster& c : want.clusters) {
      StatusOr<std::string> model = store.ReadClusterModel(latest->generation, c.cluster_id);
      if (!model.ok() || *model != c.model_blob) fail("generation model wrong or unreadable");
    }
    if (latest->assignments.size() != want.assignments.size()) fail("assignments are a mix");
  }
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) {
      fail("temporary file survived: " + e.path().string());
    }
  }
  // Every unfinished upload of an open round resumes from its durable offset and commits.
  for (const RoundInfo& r : *listed) {
    if (r.status != RoundStatus::kOpen) continue;
    for (int robot = 0; robot < 5; ++robot) {
      const auto found = store.FindUpload(r.round, Robot(robot)).value();
      if (!found || found->committed) continue;
      const std::string blob = Blob(r.round, robot);
      StatusOr<int64_t> at = store.BeginUpload(Manifest(r.round, robot));
      if (at.ok() && *at < kBlobBytes) {
        at = store.AppendChunk(r.round, Robot(robot), *at,
                               std::string_view(blob).substr(static_cast<size_t>(*at)));
      }
      if (!at.ok() || !store.CommitUpload(r.round, Robot(robot)).ok()) {
        fail(fmt::format("round {} {}: did not resume and commit", r.round, Robot(robot)));
      }
    }
  }
  return bad;
}

TEST(StateStorePowerLoss, RecoveryKeepsEveryAcknowledgementAtEveryPowerCut) {
  ScratchDir scratch;
  const std::string dir = scratch.Sub("state");
  ASSERT_TRUE(base::MakeDirectories(dir, 0700).ok());
  std::vector<Ack> acks;
  PowerLossSimulator sim(dir, [&acks] { return static_cast<int64_t>(acks.size()); });
  {
    SyncReportingVfs vfs(&sim);
    RunWorkload(dir, sim, acks);
  }
  if (HasFatalFailure()) return;
  int file_events = 0, dir_events = 0, failed_images = 0;
  int64_t prefixes_checked = 0, commits_checked = 0;
  for (size_t i = 0; i < sim.images().size(); ++i) {
    const PowerLossSimulator::Image& image = sim.images()[i];
    file_events += image.event.rfind("file ", 0) == 0;
    dir_events += image.event.rfind("dir ", 0) == 0;
    const Owed owed = OwedAfter(acks, image.acks);
    prefixes_checked += static_cast<int64_t>(owed.prefix.size());
    commits_checked += static_cast<int64_t>(owed.committed.size());
    const std::string out = scratch.Sub(fmt::format("image-{}", i));
    ASSERT_TRUE(sim.Materialize(image, out).ok());
    const std::vector<std::string> bad = CheckRecovered(out, owed);
    failed_images += !bad.empty();
    for (const std::string& b : bad) {
      ADD_FAILURE() << "power cut " << i << " (before " << image.event << ", " << image.acks
                    << " acknowledgements): " << b;
    }
    fs::remove_all(out);
  }
  // The figure quoted in docs/reliability.md (Power loss).
  std::printf("power loss: %zu cuts (before %d file and %d directory fsyncs, and at the end), "
              "%zu acknowledgements in the workload, %lld acknowledged prefixes and %lld "
              "commits checked over all cuts, %d cuts failed the invariant\n",
              sim.images().size(), file_events, dir_events, acks.size(),
              static_cast<long long>(prefixes_checked), static_cast<long long>(commits_checked),
              failed_images);
  EXPECT_GT(file_events, 20);
  EXPECT_GT(dir_events, 10);
}

}  // namespace
}  // namespace fedec::server
