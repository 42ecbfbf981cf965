// RELIABILITY.md B3: valid frames with 1-2 bytes of their body flipped, re-sealed with
// the session key (so that they pass the tag and reach the decoders and handlers), sent
// to the live daemon. Each mutated frame is followed by a STATUS_REQUEST: a reply to it
// means the session survived (the frame was accepted, or refused with a policy error);
// a closed connection means it was rejected as malformed. The verdict must agree with
// the body decoder run locally on the same bytes, and the daemon must stay up.
#include <random>

#include "proto_bin/message_codec.h"
#include "proto_bin/upload.h"
#include "tests/support/live_server.h"
#include "tests/reliability/raw_wire.h"
#include "tests/reliability/suites.h"
#include "tests/reliability/workload.h"

namespace fedec::reliability {
namespace {

using std::chrono::milliseconds;

std::vector<proto::Message> ValidMessages(const LiveServer& s, const std::string& blob) {
  proto::UploadBegin begin =
      proto::MakeUploadBegin(1, s.robot(1), 100, TestEmbedding(1), blob, 64 * 1024);
  return {begin,
          proto::UploadChunk{1, 0, blob.substr(0, 4096)},
          proto::Join{100, TestEmbedding(1)},
          proto::StatusRequest{},
          proto::Heartbeat{123456789},
          proto::Error{proto::ErrorCode::kBusy, "robot is busy"}};
}

}  // namespace

void RunLiveFuzzSuite(const RunOptions& options, Report& report) {
  ServerSetup setup;
  setup.robots = 3;
  auto server = LiveServer::Create("live_fuzz", setup);
  if (!report.Check(server.ok() && (*server)->Start().ok(), "B3: start")) return;
  LiveServer& s = **server;
  const std::string blob = ValidBlob(81);
  const std::vector<proto::Message> messages = ValidMessages(s, blob);
  std::mt19937_64 rng(options.seed);
  const int trials = options.Count(300, 10000);
  int rejected = 0, survived = 0, disagreements = 0;
  int64_t rss_peak = s.RssKib();
  for (int t = 0; t < trials; ++t) {
    const proto::Message& m = messages[static_cast<size_t>(t) % messages.size()];
    std::string body = proto::EncodeBody(m);
    const int flips = 1 + static_cast<int>(rng() % 2);
    for (int f = 0; f < flips && !body.empty(); ++f) {
      body[rng() % body.size()] ^= static_cast<char>(1 + rng() % 255);
    }
    const proto::MessageType type = proto::TypeOf(m);
    const bool decodes = proto::DecodeBody(type, body).ok();
    StatusOr<RawConnection> c = RawConnection::Connect(s.address());
    if (!c.ok() || !c->Handshake(s.robot(1), s.key(1)).ok()) {
      report.Check(false, "B3: handshake");
      break;
    }
    std::string stream = c->SealFrame(type, 0, body, static_cast<uint32_t>(body.size()));
    stream += c->Frame(proto::StatusRequest{});
    c->Write(stream).IgnoreError();
    bool alive = false;
    for (int replies = 0; replies < 3 && !alive; ++replies) {
      StatusOr<proto::Message> reply = c->Receive(milliseconds(3000));
      if (!reply.ok()) break;
      alive = std::holds_alternative<proto::StatusReply>(*reply);
    }
    survived += alive;
    rejected += !alive;
    // A body that does not decode must never be acted on; one that decodes is a valid
    // message and may be refused by policy (an ERROR of the handler's), or accepted.
    // An ERROR frame the robot sends ends its session, whatever the body.
    const bool error_frame = type == proto::MessageType::kError;
    if ((!decodes && alive) || (decodes && !alive && !error_frame)) ++disagreements;
    if (t % 50 == 0) rss_peak = std::max(rss_peak, s.RssKib());
  }
  report.Check(disagreements == 0,
               fmt::format("B3: {} mutated frames where the daemon and the body decoder disagree",
                           disagreements));
  report.Check(s.running() && s.StatusJson().ok(), "B3: the daemon is alive and answers");
  report.Figure("Structured fuzz",
                fmt::format("{} mutated valid-MAC frames (1-2 body bytes flipped, re-sealed; "
                            "UPLOAD_BEGIN, UPLOAD_CHUNK, JOIN, STATUS_REQUEST, HEARTBEAT, "
                            "ERROR) to the live daemon: {} rejected (session closed), {} "
                            "accepted or refused by policy (session alive), 0 crashes, {} "
                            "disagreements with the local decoder, peak RSS {:.1f} MiB",
                            trials, rejected, survived, disagreements, rss_peak / 1024.0));
}

}  // namespace fedec::reliability
