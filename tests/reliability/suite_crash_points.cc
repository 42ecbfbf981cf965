// RELIABILITY.md C2 (server SIGKILLed at each crash point of the durability protocol),
// C8 (fsync EIO and a full disk) and E4 (SIGTERM during an upload): after each, the
// restarted server must hold every upload it acknowledged, byte for byte.
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <fstream>
#include <thread>

#include "common/base/files.h"
#include "common/base/stats.h"
#include "proto_bin/blob_format.h"
#include "tests/support/live_server.h"
#include "tests/reliability/suites.h"
#include "tests/reliability/workload.h"

namespace fedec::reliability {
namespace {

using std::chrono::milliseconds;
constexpr uint32_t kChunk = 256 * 1024;
constexpr int kUploaders = 5;

struct Tally {
  int trials = 0;
  int acked_uploads = 0;  // Uploads whose final ACK the robot saw before the kill.
  int acked_prefixes = 0;  // Partial uploads with at least one ACK.
  int lost = 0;            // ACKed bytes or uploads missing after the restart.
  std::vector<double> ready_s;
};

bool KilledBySigkill(const StatusOr<int>& status) {
  return status.ok() && WIFSIGNALED(*status) && WTERMSIG(*status) == SIGKILL;
}

// After a restart: every ACKed prefix is still durable, every ACKed upload is committed
// and its stored blob has the robot's sha256.
void VerifyAcked(const LiveServer& server, const std::vector<std::string>& blobs,
                 const std::vector<uint64_t>& acks, const std::string& what, Report& report,
                 Tally& tally) {
  for (int r = 1; r <= kUploaders; ++r) {
    const std::string& blob = blobs[static_cast<size_t>(r)];
    const uint64_t acked = acks[static_cast<size_t>(r)];
    if (acked == 0) continue;
    const bool complete = acked == blob.size();
    (complete ? tally.acked_uploads : tally.acked_prefixes) += 1;
    StatusOr<uint64_t> offset = ResumeOffset(server, r, 1, blob, kChunk);
    bool ok = offset.ok() && *offset >= acked;
    if (ok && complete) {
      StatusOr<std::string> stored =
          base::ReadFile(fmt::format("{}/uploads/1/{}.blob", server.state_dir(), server.robot(r)));
      ok = stored.ok() && proto::Sha256Of(*stored) == proto::Sha256Of(blob);
    }
    tally.lost += !ok;
    report.Check(ok, fmt::format("{}: robot {} had {} of {} bytes ACKed; after the restart the "
                                 "server resumes at {}", what, r, acked, blob.size(),
                                 offset.ok() ? std::to_string(*offset) : offset.status().ToString()));
  }
}

std::vector<std::string> Blobs() {
  std::vector<std::string> blobs(kUploaders + 1);
  for (int r = 1; r <= kUploaders; ++r) blobs[static_cast<size_t>(r)] = ValidBlob(100 + r);
  return blobs;
}

// Robots 1..5 upload one after another until the server goes away; returns their ACKs.
std::vector<uint64_t> UploadUntilDown(const LiveServer& server,
                                      const std::vector<std::string>& blobs) {
  std::vector<uint64_t> acks(kUploaders + 1, 0);
  for (int r = 1; r <= kUploaders; ++r) {
    std::atomic<uint64_t> ack{0};
    UploadOutcome o = UploadAs(server, r, 1, blobs[static_cast<size_t>(r)], kChunk, 0, &ack);
    acks[static_cast<size_t>(r)] = ack.load();
    if (!o.status.ok()) break;
  }
  return acks;
}

void UploadCrashTrial(const std::string& point, int n, const std::vector<std::string>& blobs,
                      Report& report, Tally& tally) {
  ServerSetup setup;
  setup.robots = kUploaders + 1;
  auto server = LiveServer::Create("crash", setup);
  if (!report.Check(server.ok(), "C2: create")) return;
  LiveServer& s = **server;
  const std::string env = fmt::format("--test-crash-point {}:{}", point, n);
  if (!report.Check(s.Start({}, {"--test-crash-point", fmt::format("{}:{}", point, n)}).ok(),
                    "C2: start with " + env))
    return;
  std::vector<uint64_t> acks = UploadUntilDown(s, blobs);
  StatusOr<int> exit = s.WaitForExit(milliseconds(10000));
  if (!exit.ok()) s.Kill();  // Past the last hit of the point: an ordinary kill.
  report.Check(!exit.ok() || KilledBySigkill(exit), "C2: " + env + " ends in SIGKILL");
  ++tally.trials;
  Status restarted = s.Start();
  if (!report.Check(restarted.ok(), "C2: restart after " + env + ": " + restarted.ToString() +
                                        s.LogTail())) {
    ++tally.lost;
    return;
  }
  tally.ready_s.push_back(s.last_ready_s());
  VerifyAcked(s, blobs, acks, "C2 " + env, report, tally);
}

// Crash while a round is being aggregated: the restarted server must finish that round
// (one generation, never a half-written one) and serve its models.
void AggregationCrashTrial(const std::string& point, int n, const std::vector<std::string>& blobs,
                           Report& report, Tally& tally) {
  ServerSetup setup;
  setup.robots = 3;
  setup.expected_robots = 2;
  auto server = LiveServer::Create("crash_gen", setup);
  if (!report.Check(server.ok(), "C2: create")) return;
  LiveServer& s = **server;
  const std::string env = fmt::format("--test-crash-point {}:{}", point, n);
  if (!report.Check(s.Start({}, {"--test-crash-point", fmt::format("{}:{}", point, n)}).ok(),
                    "C2: start with " + env))
    return;
  for (int r = 1; r <= 2; ++r) {
    (void)UploadAs(s, r, 1, blobs[static_cast<size_t>(r)], kChunk);
  }
  StatusOr<int> exit = s.WaitForExit(milliseconds(15000));
  if (!exit.ok()) s.Kill();
  report.Check(KilledBySigkill(exit), "C2: " + env + " is reached during aggregation");
  ++tally.trials;
  Status restarted = s.Start();
  if (!report.Check(restarted.ok(), "C2: restart after " + env + s.LogTail())) {
    ++tally.lost;
    return;
  }
  tally.ready_s.push_back(s.last_ready_s());
  ++tally.acked_uploads;
  bool aggregated = false;
  for (int i = 0; i < 150 && !aggregated; ++i) {
    StatusOr<nlohmann::json> st = s.StatusJson();
    aggregated = st.ok() && (*st)["latest_closed_round"] == 1;
    if (!aggregated) std::this_thread::sleep_for(milliseconds(100));
  }
  StatusOr<proto::ClientSession> session = s.Connect(1);
  bool model_ok = false;
  if (aggregated && session.ok() && session->Send(proto::ModelRequest{0}).ok()) {
    StatusOr<proto::Message> m = session->Receive();
    const auto* model = m.ok() ? std::get_if<proto::ModelMsg>(&*m) : nullptr;
    model_ok = model != nullptr && model->round == 1 && proto::DecodeBlob(model->blob).ok();
  }
  tally.lost += !(aggregated && model_ok);
  report.Check(aggregated && model_ok,
               "C2 " + env + ": after the restart round 1 is aggregated once and its model decodes");
}

// C8: fsync fails with EIO (LD_PRELOAD shim) in the middle of an upload.
void FsyncFailure(const std::vector<std::string>& blobs, Report& report) {
  ServerSetup setup;
  setup.robots = 3;
  auto server = LiveServer::Create("fsync", setup);
  if (!report.Check(server.ok(), "C8: create")) return;
  LiveServer& s = **server;
  const std::string trigger = s.dir() + "/fail_fsync_now";
  const std::string shim = std::string(FEDEC_BINARY_DIR) + "/tests/reliability/libfail_fsync_shim.so";
  if (!report.Check(s.Start({"LD_PRELOAD=" + shim, "FEDEC_FAIL_FSYNC_FILE=" + trigger}).ok(),
                    "C8: start under the fsync shim")) {
    return;
  }
  std::vector<uint64_t> acks(kUploaders + 1, 0);
  std::atomic<uint64_t> ack{0};
  report.Check(UploadAs(s, 1, 1, blobs[1], kChunk, 0, &ack).status.ok(), "C8: upload before");
  acks[1] = ack.load();
  std::atomic<uint64_t> ack2{0};
  UploadOutcome failed;
  std::thread upload([&] { failed = UploadAs(s, 2, 1, blobs[2], kChunk, 8e6, &ack2); });
  for (int i = 0; i < 500 && ack2.load() < kChunk; ++i) std::this_thread::sleep_for(milliseconds(10));
  std::ofstream(trigger) << "now\n";  // The disk fails from the next fsync on.
  upload.join();
  acks[2] = ack2.load();
  report.Check(!failed.status.ok(), "C8: an upload whose fsync fails is not acknowledged whole");
  StatusOr<int> exit = s.WaitForExit(milliseconds(10000));
  report.Check(exit.ok() && WIFEXITED(*exit) && WEXITSTATUS(*exit) != 0,
               "C8: the server fails stop (exits non-zero) after an fsync error" + s.LogTail(800));
  if (!exit.ok()) s.Kill();
  ::unlink(trigger.c_str());
  if (!report.Check(s.Start().ok(), "C8: restart after the fsync failure")) return;
  Tally tally;
  VerifyAcked(s, blobs, acks, "C8 fsync EIO", report, tally);
  report.Figure("Disk faults", fmt::format("fsync EIO mid-upload: server exit status {}, robot 2 "
                                           "had {} of {} bytes ACKed, {} ACKed bytes lost after "
                                           "restart",
                                           exit.ok() ? WEXITSTATUS(*exit) : -1, acks[2],
                                           blobs[2].size(), tally.lost));
}

// C8: the state directory on a 3 MiB tmpfs: the second upload runs out of space.
void FullDisk(const std::vector<std::string>& blobs, Report& report) {
  ServerSetup setup;
  setup.robots = 3;
  auto server = LiveServer::Create("enospc", setup);
  if (!report.Check(server.ok(), "C8: create")) return;
  LiveServer& s = **server;
  ::mkdir(s.state_dir().c_str(), 0700);
  if (::mount("fedec_rel", s.state_dir().c_str(), "tmpfs", 0, "size=3m,mode=0700") != 0) {
    report.Skip("C8 full disk", "cannot mount a tmpfs here (needs root)");
    return;
  }
  std::vector<uint64_t> acks(kUploaders + 1, 0);
  if (report.Check(s.Start().ok(), "C8: start on a 3 MiB tmpfs")) {
    for (int r = 1; r <= 2; ++r) {
      std::atomic<uint64_t> ack{0};
      UploadOutcome o = UploadAs(s, r, 1, blobs[static_cast<size_t>(r)], kChunk, 0, &ack);
      acks[static_cast<size_t>(r)] = ack.load();
      if (r == 2) report.Check(!o.status.ok(), "C8: the upload that does not fit is refused");
    }
    s.Kill();
    Tally tally;
    if (report.Check(s.Start().ok(), "C8: restart on the full tmpfs" + s.LogTail(800))) {
      VerifyAcked(s, blobs, acks, "C8 ENOSPC", report, tally);
    }
    report.Figure("Disk faults", fmt::format("ENOSPC (3 MiB tmpfs): robot 2 ACKed {} of {} bytes "
                                             "before the disk filled; {} ACKed bytes lost after "
                                             "restart; server alive: {}",
                                             acks[2], blobs[2].size(), tally.lost, s.running()));
    s.Kill();
  }
  ::umount2(s.state_dir().c_str(), MNT_DETACH);
}

// E4: SIGTERM while a robot uploads at 4 Mbit/s.
void SigtermDuringUpload(const std::vector<std::string>& blobs, Report& report) {
  ServerSetup setup;
  setup.robots = 3;
  auto server = LiveServer::Create("sigterm", setup);
  if (!report.Check(server.ok() && (*server)->Start().ok(), "E4: start")) return;
  LiveServer& s = **server;
  std::vector<uint64_t> acks(kUploaders + 1, 0);
  std::atomic<uint64_t> ack{0};
  std::thread upload([&] { (void)UploadAs(s, 1, 1, blobs[1], 64 * 1024, 4e6, &ack); });
  for (int i = 0; i < 200 && ack.load() < 256 * 1024; ++i) std::this_thread::sleep_for(milliseconds(10));
  const auto t0 = std::chrono::steady_clock::now();
  StatusOr<int> exit = s.Stop();
  const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  upload.join();
  acks[1] = ack.load();
  report.Check(exit.ok() && WIFEXITED(*exit) && WEXITSTATUS(*exit) == 0 && stop_s < 30,
               fmt::format("E4: SIGTERM during an upload: exit 0 within TimeoutStopSec=30 (took "
                           "{:.2f} s)", stop_s));
  Tally tally;
  if (report.Check(s.Start().ok(), "E4: restart")) {
    VerifyAcked(s, blobs, acks, "E4 SIGTERM", report, tally);
  }
  report.Figure("systemd", fmt::format("SIGTERM mid-upload ({} bytes ACKed): exit status {} after "
                                       "{:.2f} s; {} ACKed bytes lost after restart",
                                       acks[1], exit.ok() ? WEXITSTATUS(*exit) : -1, stop_s,
                                       tally.lost));
}

}  // namespace

void RunCrashPointSuite(const RunOptions& options, Report& report) {
  const std::vector<std::string> blobs = Blobs();
  const int trials = options.Count(2, 20);
  const int chunks = static_cast<int>(blobs[1].size() / kChunk) + 1;
  Tally tally;
  int points = 0;
  for (const char* point : {"chunk_written", "chunk_synced", "upload_renamed"}) {
    ++points;
    for (int t = 0; t < trials; ++t) {
      // Spread the hit over the robots' uploads: the n-th chunk (or commit) of the run.
      const int span = std::string(point) == "upload_renamed" ? kUploaders : kUploaders * chunks;
      UploadCrashTrial(point, 1 + (t * 7 + 3) % span, blobs, report, tally);
    }
  }
  for (const char* point : {"generation_blob_written", "generation_blobs_done"}) {
    ++points;
    for (int t = 0; t < trials; ++t) AggregationCrashTrial(point, 1, blobs, report, tally);
  }
  report.Check(tally.lost == 0, fmt::format("C2: {} ACKed uploads or prefixes lost", tally.lost));
  report.Figure("Crash safety",
                fmt::format("{} server SIGKILLs across {} crash points x {} trials: {} ACKed "
                            "uploads + {} ACKed prefixes checked, {} lost, {} corrupted states; "
                            "restart-to-READY p50/p95 = {:.2f}/{:.2f} s",
                            tally.trials, points, trials, tally.acked_uploads, tally.acked_prefixes,
                            tally.lost, tally.lost, base::Quantile(tally.ready_s, 0.5),
                            base::Quantile(tally.ready_s, 0.95)));
  FsyncFailure(blobs, report);
  FullDisk(blobs, report);
  SigtermDuringUpload(blobs, report);
}

}  // namespace fedec::reliability
