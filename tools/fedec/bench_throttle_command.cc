// `fedec bench throttle [--mbytes M] [--rate-mbps R] [--chunk-kib C] [--tbf] [--json PATH]`:
// the goodput of an upload through the real session code (handshake, sealed frames,
// UPLOAD_BEGIN / UPLOAD_CHUNK / CHUNK_ACK) over loopback, paced by the token bucket at R
// Mbit/s, against the set rate (RELIABILITY.md F1).
//
// With --tbf (the default) and when run as root with iproute2, it also measures the
// kernel's shaper as a reference (F2): it creates a network namespace and a veth pair with
// `tc qdisc ... tbf rate R mbit` on the robot's side, runs the server thread inside the
// namespace (setns), transfers once unthrottled and once with the app bucket on top, and
// removes the namespace. Without root or iproute2 it says so and skips that part.
#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <future>
#include <random>
#include <string>
#include <thread>

#include "common/base/config.h"
#include "common/base/files.h"
#include "fmt/format.h"
#include "nlohmann/json.hpp"
#include "proto_bin/session.h"
#include "tools/bench_upload/tbf_namespace.h"
#include "tools/fedec/commands.h"

namespace fedec::tools {
namespace {

using SteadyClock = std::chrono::steady_clock;

struct Transfer {
  std::string what;
  double rate_mbps = 0;  // App bucket; 0 = none.
  uint64_t payload_bytes = 0;
  uint64_t wire_bytes = 0;
  double seconds = 0;
  nlohmann::json Json() const {
    const double goodput = double(payload_bytes) * 8 / seconds / 1e6;
    return {{"what", what},
            {"app_rate_mbps", rate_mbps},
            {"bytes", payload_bytes},
            {"wire_bytes", wire_bytes},
            {"seconds", seconds},
            {"goodput_mbps", goodput},
            {"wire_mbps", double(wire_bytes) * 8 / seconds / 1e6}};
  }
};

const proto::Psk kBenchKey = [] {
  proto::Psk k{};
  k.fill(0x42);
  return k;
}();

// The server side: accepts one robot, acknowledges every chunk, until `total` bytes.
Status Serve(net::Listener listener, uint64_t total) {
  ASSIGN_OR_RETURN(net::Socket socket, listener.Accept(std::chrono::milliseconds(10000)));
  ASSIGN_OR_RETURN(proto::ServerSession session,
                   proto::ServerSession::Accept(
                       std::move(socket), [](const std::string&) -> StatusOr<proto::Psk> {
                         return kBenchKey;
                       }));
  uint64_t durable = 0;
  while (durable < total) {
    ASSIGN_OR_RETURN(proto::Message m, session.Receive());
    if (auto* begin = std::get_if<proto::UploadBegin>(&m)) {
      RETURN_IF_ERROR(session.Send(proto::ChunkAck{begin->round, 0}));
    } else if (auto* chunk = std::get_if<proto::UploadChunk>(&m)) {
      durable = chunk->offset + chunk->bytes.size();
      RETURN_IF_ERROR(session.Send(proto::ChunkAck{chunk->round, durable}));
    }
  }
  return OkStatus();
}

// One upload of `total` bytes in `chunk` pieces; the server thread joins netns_fd first
// when it is >= 0 and listens on `server_host`.
StatusOr<Transfer> RunTransfer(const std::string& what, const std::string& server_host,
                               int netns_fd, double rate_mbps, uint64_t total, uint64_t chunk) {
  std::promise<StatusOr<uint16_t>> port;
  std::future<StatusOr<uint16_t>> port_ready = port.get_future();
  Status server_status;
  std::thread server([&] {
    if (netns_fd >= 0 && setns(netns_fd, CLONE_NEWNET) != 0) {
      port.set_value(ErrnoToStatus(errno, "setns into the benchmark namespace"));
      return;
    }
    StatusOr<net::Listener> l = net::Listener::Bind({server_host, 0});
    if (!l.ok()) return port.set_value(l.status());
    port.set_value(l->port());
    server_status = Serve(std::move(*l), total);
  });
  auto finish = [&](Status s) -> Status {
    server.join();
    return s.ok() ? server_status : s;
  };
  StatusOr<uint16_t> p = port_ready.get();
  if (!p.ok()) return finish(p.status());
  proto::SessionOptions options;
  options.send_rate_bits_per_s = rate_mbps * 1e6;
  StatusOr<proto::ClientSession> client =
      proto::ClientSession::Connect({server_host, *p}, "bench", kBenchKey, options);
  if (!client.ok()) return finish(client.status());
  std::string data(chunk, '\0');
  std::mt19937_64 rng(1);
  for (size_t i = 0; i + 8 <= data.size(); i += 8) {
    const uint64_t r = rng();
    std::memcpy(data.data() + i, &r, 8);
  }
  Status s = client->Send(proto::UploadBegin{1, "bench", 1, {}, {}, total, uint32_t(chunk)});
  StatusOr<proto::Message> ack = s.ok() ? client->Receive() : StatusOr<proto::Message>(s);
  if (!ack.ok()) return finish(ack.status());
  const uint64_t wire_start = client->bytes_sent();
  const auto start = SteadyClock::now();
  for (uint64_t offset = 0; offset < total && s.ok(); offset += chunk) {
    const uint64_t n = std::min<uint64_t>(chunk, total - offset);
    s = client->Send(proto::UploadChunk{1, offset, data.substr(0, n)});
  }
  uint64_t durable = 0;
  while (s.ok() && durable < total) {
    StatusOr<proto::Message> m = client->Receive();
    if (!m.ok()) s = m.status();
    else if (auto* a = std::get_if<proto::ChunkAck>(&*m)) durable = a->durable_bytes;
  }
  Transfer t{what, rate_mbps, total, client->bytes_sent() - wire_start, 0};
  t.seconds = std::chrono::duration<double>(SteadyClock::now() - start).count();
  RETURN_IF_ERROR(finish(s));
  return t;
}

using bench_upload::TbfNamespace;

void Print(const Transfer& t, double rate_mbps) {
  const nlohmann::json j = t.Json();
  const double goodput = j["goodput_mbps"].get<double>();
  std::printf("%-34s %8.2f s  goodput %7.3f Mbit/s  (%+.2f %% vs %.1f)\n", t.what.c_str(),
              t.seconds, goodput, (goodput / rate_mbps - 1) * 100, rate_mbps);
}

}  // namespace

int RunBenchThrottle(int argc, char** argv) {
  double mbytes = 20, rate_mbps = 12;
  int chunk_kib = 1024;
  bool tbf = true;
  std::string json_path;
  base::ConfigSchema schema("fedec bench throttle",
                            "Goodput of a throttled upload through the session code over "
                            "loopback, and (as root) under a kernel tbf shaper.",
                            /*with_config_file=*/false);
  schema.Double("mbytes", &mbytes, 0.1, 10000, "bytes to upload, in MB (10^6)");
  schema.Double("rate_mbps", &rate_mbps, 0.1, 10000, "throttle rate in Mbit/s");
  schema.Int("chunk_kib", &chunk_kib, 1, 4096, "upload chunk size in KiB");
  schema.Bool("tbf", &tbf, "also measure a tc tbf shaper in a network namespace (needs root)");
  schema.String("json", &json_path, "write the results as JSON to this file");
  StatusOr<base::CommandLine> cl = schema.Parse(argc, argv);
  if (!cl.ok()) return std::fprintf(stderr, "%s\n", cl.status().ToString().c_str()), 2;
  if (cl->exit) return cl->exit_code;
  const uint64_t total = static_cast<uint64_t>(mbytes * 1e6);
  const uint64_t chunk = static_cast<uint64_t>(chunk_kib) * 1024;
  nlohmann::json out = {{"rate_mbps", rate_mbps}, {"bytes", total}, {"chunk_bytes", chunk},
                        {"burst_bytes", net::kDefaultBurstBytes},
                        {"transfers", nlohmann::json::array()}};
  auto run = [&](const std::string& what, const std::string& host, int fd, double app_rate) {
    std::fprintf(stderr, "%s: uploading %.1f MB ...\n", what.c_str(), mbytes);
    StatusOr<Transfer> t = RunTransfer(what, host, fd, app_rate, total, chunk);
    if (!t.ok()) {
      std::fprintf(stderr, "fedec bench throttle: %s: %s\n", what.c_str(), t.status().ToString().c_str());
      return false;
    }
    Print(*t, rate_mbps);
    out["transfers"].push_back(t->Json());
    return true;
  };
  if (!run("loopback, app bucket", "127.0.0.1", -1, rate_mbps)) return 1;
  std::string tbf_skip;
  if (!tbf) {
    tbf_skip = "--tbf=false";
  } else if (tbf_skip = TbfNamespace::WhyUnavailable(); tbf_skip.empty()) {
    TbfNamespace ns(rate_mbps);
    if (!ns.error().empty()) {
      tbf_skip = ns.error();
    } else if (!run("veth + tc tbf, no app bucket", bench_upload::kTbfNamespaceAddress, ns.fd(),
                    0) ||
               !run("veth + tc tbf + app bucket", bench_upload::kTbfNamespaceAddress, ns.fd(),
                    rate_mbps)) {
      return 1;
    }
  }
  if (!tbf_skip.empty()) {
    std::printf("kernel tbf reference skipped: %s\n", tbf_skip.c_str());
    out["tbf_skipped"] = tbf_skip;
  }
  const double loop = out["transfers"][0]["goodput_mbps"].get<double>();
  out["app_goodput_error_pct"] = (loop / rate_mbps - 1) * 100;
  if (!json_path.empty()) {
    Status s = base::WriteFileAtomically(json_path, out.dump(2) + "\n");
    if (!s.ok()) return std::fprintf(stderr, "fedec bench throttle: %s\n", s.ToString().c_str()), 1;
  }
  return 0;
}

}  // namespace fedec::tools
