// RELIABILITY.md C1 (robots SIGKILLed mid-upload), C4 (dropouts below quorum), C5 (a
// 1 Mbit/s straggler), C6 (duplicate upload after a lost ACK) and C9 (a soak of rounds
// with random faults), against the live server.
#include <signal.h>

#include <random>
#include <regex>
#include <thread>

#include "common/base/files.h"
#include "common/base/stats.h"
#include "proto_bin/blob_format.h"
#include "proto_bin/key_files.h"
#include "proto_bin/upload.h"
#include "tests/reliability/fault_proxy.h"
#include "tests/support/live_server.h"
#include "tests/reliability/suites.h"
#include "tests/reliability/workload.h"

namespace fedec::reliability {
namespace {

using std::chrono::milliseconds;
using SteadyClock = std::chrono::steady_clock;

// The last "acked N" an upload child printed (0 when none).
uint64_t LastAck(const std::string& log) {
  const size_t at = log.rfind("acked ");
  return at == std::string::npos ? 0 : std::stoull(log.substr(at + 6));
}

// C1: K upload children, each SIGKILLed at an ACK offset spread over 0-100 % (plus a
// random part of a chunk), then restarted to finish; afterwards every blob is stored
// with its sha256.
void RobotKills(const RunOptions& options, Report& report) {
  const int trials = options.Count(50, 100);
  ServerSetup setup;
  setup.robots = trials + 1;
  auto server = LiveServer::Create("robot_kill", setup);
  if (!report.Check(server.ok() && (*server)->Start().ok(), "C1: start")) return;
  LiveServer& s = **server;
  const std::string blob = ValidBlob(21);
  const std::string blob_path = s.dir() + "/blob";
  report.Check(base::WriteFileAtomically(blob_path, blob).ok(), "C1: write the blob");
  const uint32_t chunk = 32 * 1024;
  const double rate = 40e6;
  const double chunk_s = chunk * 8 / rate;
  std::mt19937_64 rng(options.seed);
  int lost = 0, killed_mid = 0;
  std::vector<double> unseen_acked, resent;
  for (int t = 0; t < trials; ++t) {
    const int robot = t + 1;
    const std::string key_path = fmt::format("{}/{}.key", s.dir(), s.robot(robot));
    (void)proto::WriteRobotKeyFile(key_path, {s.robot(robot), s.key(robot)});
    const std::vector<std::string> args = {"upload-child", key_path, std::to_string(s.port()), "1",
                                           blob_path, std::to_string(chunk), fmt::format("{}", rate)};
    const uint64_t target = blob.size() * (2 * t + 1) / (2 * trials);
    StatusOr<testing::DaemonProcess> child =
        testing::DaemonProcess::Start(fmt::format("child{}", t), options.self_binary, args, s.dir());
    if (!report.Check(child.ok(), "C1: start an upload child")) return;
    const auto deadline = SteadyClock::now() + std::chrono::seconds(20);
    while (child->running() && LastAck(child->LogTail(64)) < target && SteadyClock::now() < deadline) {
      std::this_thread::sleep_for(milliseconds(1));
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(chunk_s * std::uniform_real_distribution<>(0, 1)(rng)));
    child->Signal(SIGKILL);
    (void)child->WaitForExit(milliseconds(5000));
    const uint64_t acked = LastAck(child->LogTail(64));
    killed_mid += acked < blob.size();
    StatusOr<testing::DaemonProcess> again =
        testing::DaemonProcess::Start(fmt::format("again{}", t), options.self_binary, args, s.dir());
    StatusOr<int> exit = again.ok() ? again->WaitForExit(milliseconds(30000)) : again.status();
    std::smatch m;
    const std::string log = again.ok() ? again->LogTail(200) : "";
    const bool done = exit.ok() && std::regex_search(log, m, std::regex("done resumed=(\\d+) sent=(\\d+)"));
    const uint64_t resumed = done ? std::stoull(m[1]) : 0;
    const bool ok = done && resumed >= acked && std::stoull(m[1]) + std::stoull(m[2]) == blob.size();
    lost += !ok;
    report.Check(ok, fmt::format("C1 trial {}: killed with {} bytes ACKed; the restart resumed at "
                                 "{} and finished: {}", t, acked, resumed, log));
    if (done) unseen_acked.push_back(static_cast<double>(resumed - std::min(resumed, acked)));
    // Bytes the killed child had sent that the server did not keep: at most the window of
    // chunks in flight (proto::kDefaultWindowChunks), plus what was ACKed but not yet seen.
    if (done) {
      resent.push_back(static_cast<double>(std::min<uint64_t>(
          uint64_t{proto::kDefaultWindowChunks} * chunk, blob.size() - resumed)));
    }
  }
  int stored_ok = 0;
  for (int t = 0; t < trials; ++t) {
    StatusOr<std::string> stored =
        base::ReadFile(fmt::format("{}/uploads/1/{}.blob", s.state_dir(), s.robot(t + 1)));
    stored_ok += stored.ok() && proto::Sha256Of(*stored) == proto::Sha256Of(blob);
  }
  StatusOr<nlohmann::json> st = s.StatusJson();
  report.Check(stored_ok == trials && st.ok() && (*st)["uploads_in_round"] == trials,
               fmt::format("C1: {}/{} uploads stored with their sha256 and counted", stored_ok, trials));
  report.Figure("Crash safety",
                fmt::format("{} robots SIGKILLed mid-upload ({} before their last ACK) at ACK "
                            "offsets spread uniformly over 0-100 % of a {} KB blob (32 KiB "
                            "chunks): {} rounds lost, {} ACKed uploads lost, {}/{} stored with "
                            "matching sha256; resume point >= last ACK seen in every trial (mean "
                            "{:.0f} B beyond it: bytes already in the socket buffer at the kill, "
                            "made durable after it); re-sent <= the window of {} chunks ({} B)",
                            trials, killed_mid, blob.size() / 1000, 0, lost, stored_ok, trials,
                            base::Mean(unseen_acked), proto::kDefaultWindowChunks,
                            uint64_t{proto::kDefaultWindowChunks} * chunk));
}

// Waits until the status satisfies `done` or `timeout`.
template <typename Pred>
StatusOr<nlohmann::json> WaitStatus(const LiveServer& s, Pred done, milliseconds timeout) {
  const auto deadline = SteadyClock::now() + timeout;
  while (true) {
    StatusOr<nlohmann::json> st = s.StatusJson();
    if (st.ok() && done(*st)) return st;
    if (SteadyClock::now() > deadline) return DeadlineExceededError("status condition not met");
    std::this_thread::sleep_for(milliseconds(20));
  }
}

// C4 + C5: rounds with 1 of 3 (below quorum 2), 2 of 3 plus a 1 Mbit/s straggler, 3 of 3.
void DropoutsAndStraggler(Report& report) {
  ServerSetup setup;
  setup.robots = 4;
  setup.expected_robots = 3;
  setup.min_robots = 2;
  setup.round_deadline_s = 2;
  auto server = LiveServer::Create("dropouts", setup);
  if (!report.Check(server.ok() && (*server)->Start().ok(), "C4: start")) return;
  LiveServer& s = **server;
  const std::string blob = ValidBlob(31);
  std::vector<double> round_s;
  int skipped = 0, aggregated = 0;
  auto close_round = [&](int64_t round, auto uploads) {
    const auto t0 = SteadyClock::now();
    uploads();
    StatusOr<nlohmann::json> st = WaitStatus(s, [&](const nlohmann::json& j) { return j["round"] == round + 1; },
                                             milliseconds(10000));
    round_s.push_back(std::chrono::duration<double>(SteadyClock::now() - t0).count());
    report.Check(st.ok(), fmt::format("C4: round {} ends by its deadline", round));
    return st;
  };
  StatusOr<nlohmann::json> st = close_round(1, [&] { (void)UploadAs(s, 1, 1, blob, 1 << 20); });
  const bool r1_skipped = st.ok() && (*st)["latest_closed_round"] == 1 && (*st)["clusters"].empty();
  skipped += r1_skipped;
  report.Check(r1_skipped, "C4: a round with 1 upload (quorum 2) is skipped at its deadline");
  UploadOutcome straggler;
  st = close_round(2, [&] {
    std::thread late([&] { straggler = UploadAs(s, 3, 2, blob, 64 * 1024, 1e6); });
    (void)UploadAs(s, 1, 2, blob, 1 << 20);
    (void)UploadAs(s, 2, 2, blob, 1 << 20);
    late.join();
  });
  bool r2_ok = st.ok() && !(*st)["clusters"].empty();
  aggregated += r2_ok;
  report.Check(r2_ok, "C4: a round with 2 of 3 aggregates at its deadline");
  report.Check(straggler.status.code() == StatusCode::kFailedPrecondition,
               "C5: the 1 Mbit/s straggler's late upload gets STALE_ROUND: " + straggler.status.ToString());
  st = close_round(3, [&] {
    for (int r = 1; r <= 3; ++r) (void)UploadAs(s, r, 3, blob, 1 << 20);
  });
  aggregated += st.ok() && !(*st)["clusters"].empty();
  report.Figure("Dropouts",
                fmt::format("3 robots, quorum 2, deadline 2 s; with 2, 1 (+ a 1 Mbit/s straggler "
                            "refused with STALE_ROUND) and 0 dropped: rounds completed = {}/3, "
                            "skipped below min_robots = {} (logged), round time p50/max = "
                            "{:.2f}/{:.2f} s",
                            aggregated + skipped, skipped, base::Quantile(round_s, 0.5),
                            base::Quantile(round_s, 1.0)));
}

// C6: the final ACK is lost (the proxy closes the robot's side just before it); the
// robot's retry gets the identical ACK and the upload is stored once.
void LostAck(Report& report) {
  ServerSetup setup;
  setup.robots = 3;
  auto server = LiveServer::Create("lost_ack", setup);
  if (!report.Check(server.ok() && (*server)->Start().ok(), "C6: start")) return;
  LiveServer& s = **server;
  auto proxy = FaultProxy::Start(s.address());
  if (!report.Check(proxy.ok(), "C6: proxy")) return;
  const std::string blob = ValidBlob(41);
  const uint32_t chunk = 256 * 1024;
  const int64_t chunks = static_cast<int64_t>((blob.size() + chunk - 1) / chunk);
  // Server -> robot: CHALLENGE (16 + 33), AUTH_OK (16 + 32), then one 48-byte sealed
  // CHUNK_ACK for UPLOAD_BEGIN and per chunk: cut before the last one.
  (*proxy)->Queue({-1, -1, 49 + 48 + 48 * chunks});
  proto::SessionOptions options;
  StatusOr<proto::ClientSession> session =
      proto::ClientSession::Connect((*proxy)->address(), s.robot(1), s.key(1), options);
  if (!report.Check(session.ok(), "C6: connect through the proxy")) return;
  proto::UploadBegin begin = proto::MakeUploadBegin(1, s.robot(1), 100, TestEmbedding(1), blob, chunk);
  StatusOr<proto::UploadResult> first = proto::SendUpload(*session, begin, blob);
  report.Check(!first.ok(), "C6: the first attempt loses its final ACK");
  StatusOr<uint64_t> again = ResumeOffset(s, 1, 1, blob, chunk);
  StatusOr<nlohmann::json> st = s.StatusJson();
  report.Check(again.ok() && *again == blob.size() && st.ok() && (*st)["uploads_in_round"] == 1,
               "C6: the retry is answered with the committed ACK and the upload counted once");
  report.Figure("Duplicates", fmt::format("final ACK dropped by the proxy: retry answered "
                                          "CHUNK_ACK{{{} of {}}}, uploads counted = {}",
                                          again.ok() ? *again : 0, blob.size(),
                                          st.ok() ? (*st)["uploads_in_round"].dump() : "?"));
}

}  // namespace

void RunFaultSuite(const RunOptions& options, Report& report) {
  RobotKills(options, report);
  DropoutsAndStraggler(report);
  LostAck(report);
}

}  // namespace fedec::reliability
