#include "tests/support/veth_namespace.h"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <regex>
#include <sstream>
#include <vector>

#include "common/base/shell_command.h"
#include "fmt/format.h"

namespace fedec::testing {
namespace {

bool Succeeds(const std::string& command) {
  return base::RunShell(command + " >/dev/null 2>&1").ok();
}

// stdout of `command`, empty on failure.
std::string Output(const std::string& command) {
  return base::RunShell(command + " 2>/dev/null").output;
}

// True when no process has the pid written in `digits` (a namespace's maker that was
// killed). Digits that are no pid (0, or out of range) are never gone.
bool ProcessIsGone(const std::string& digits) {
  const long pid = std::strtol(digits.c_str(), nullptr, 10);
  if (pid <= 0 || pid > (1L << 22)) return false;
  return kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

}  // namespace

int VethNamespace::ReapOrphans() {
  int reaped = 0;
  // `ip netns list`: "fedec-ns-<pid>-<serial> (id: N)", one a line. Deleting the namespace
  // destroys its veth end and with it the host end.
  static const std::regex kNamespace(R"(^(fedec-ns-(\d+)-\d+)\b)");
  static const std::regex kInterface(R"(^\d+: (fd(\d+)x\d+[ab])[@:])");
  std::istringstream namespaces(Output("ip netns list"));
  for (std::string line; std::getline(namespaces, line);) {
    std::smatch m;
    if (std::regex_search(line, m, kNamespace) && ProcessIsGone(m[2].str())) {
      reaped += Succeeds("ip netns del " + m[1].str());
    }
  }
  // A maker killed between `ip link add` and moving one end into its namespace leaves both
  // ends on the host.
  std::istringstream links(Output("ip -o link show"));
  for (std::string line; std::getline(links, line);) {
    std::smatch m;
    if (std::regex_search(line, m, kInterface) && ProcessIsGone(m[2].str())) {
      reaped += Succeeds("ip link del " + m[1].str());
    }
  }
  return reaped;
}

std::string VethNamespace::WhyUnavailable(bool need_nft) {
  if (geteuid() != 0) return "not root";
  if (!Succeeds("ip -V") || !Succeeds("tc -V")) return "iproute2 (ip, tc) not installed";
  if (need_nft && !Succeeds("nft --version")) return "nft (Debian package nftables) not installed";
  return "";
}

bool VethNamespace::RunAll(const std::string* commands, size_t count) {
  for (size_t i = 0; i < count; ++i) {
    if (!Succeeds(commands[i])) {
      error_ = "'" + commands[i] + "' failed";
      return false;
    }
  }
  return true;
}

VethNamespace::VethNamespace(const VethNamespaceOptions& options) : subnet_(options.subnet) {
  static std::atomic<int> next{0};
  // The whole pid in every name, so that ReapOrphans can tell whose it is. Interface
  // names are at most 15 bytes: "fd" + at most 7 digits (pid_max is at most 4194304) +
  // "x" + 2 + "a".
  const long pid = getpid();
  const int serial = next.fetch_add(1);
  ns_ = fmt::format("fedec-ns-{}-{}", pid, serial);
  host_if_ = fmt::format("fd{}x{}a", pid, serial % 100);
  ns_if_ = fmt::format("fd{}x{}b", pid, serial % 100);
  ReapOrphans();
  // A second address in the /30 (a namespace another live process made, or one a
  // different tool left) would take the route, and this link would answer nothing.
  const std::string in_use = Output(fmt::format("ip -o -4 addr show to {}.0/30", subnet_));
  if (!in_use.empty()) {
    error_ = fmt::format("subnet {}.0/30 is already on this host: {}", subnet_,
                         in_use.substr(0, in_use.find('\n')));
    return;
  }
  const std::string in_ns = "ip netns exec " + ns_ + " ";
  std::vector<std::string> cmds = {
      "ip netns add " + ns_,
      fmt::format("ip link add {} type veth peer name {}", host_if_, ns_if_),
      fmt::format("ip link set {} netns {}", ns_if_, ns_),
      fmt::format("ip addr add {}/30 dev {}", host_address(), host_if_),
      fmt::format("ip link set {} up", host_if_),
      fmt::format("{}ip addr add {}/30 dev {}", in_ns, ns_address(), ns_if_),
      fmt::format("{}ip link set {} up", in_ns, ns_if_),
      in_ns + "ip link set lo up"};
  if (options.tbf_rate_mbps > 0) {
    cmds.push_back(fmt::format("{}tc qdisc add dev {} root tbf rate {}mbit burst 32kbit "
                               "latency 400ms", options.shape_ns_end ? in_ns : "",
                               options.shape_ns_end ? ns_if_ : host_if_, options.tbf_rate_mbps));
  }
  if (options.drop_percent > 0) {
    const int per_10000 = static_cast<int>(std::lround(options.drop_percent * 100));
    cmds.push_back(fmt::format("ip link set dev {} gso_max_segs 1", host_if_));
    cmds.push_back(fmt::format("{}ip link set dev {} gso_max_segs 1", in_ns, ns_if_));
    cmds.push_back(in_ns + "nft add table inet fedec_loss");
    for (const char* hook : {"input", "output"}) {
      cmds.push_back(fmt::format("{}nft add chain inet fedec_loss {} '{{ type filter hook {} "
                                 "priority 0; }}'", in_ns, hook, hook));
      cmds.push_back(fmt::format("{}nft add rule inet fedec_loss {} 'meta iifname != \"lo\" "
                                 "meta oifname != \"lo\" counter'", in_ns, hook));
      cmds.push_back(fmt::format("{}nft add rule inet fedec_loss {} 'meta iifname != \"lo\" "
                                 "meta oifname != \"lo\" numgen random mod 10000 < {} counter "
                                 "drop'", in_ns, hook, per_10000));
    }
  }
  if (!RunAll(cmds.data(), cmds.size())) return;
  fd_ = open(("/var/run/netns/" + ns_).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) error_ = "cannot open /var/run/netns/" + ns_;
}

VethNamespace::~VethNamespace() {
  if (fd_ >= 0) close(fd_);
  (void)Succeeds("ip link del " + host_if_);
  (void)Succeeds("ip netns del " + ns_);
}

std::string VethNamespace::DropCounters() const {
  long seen = 0, dropped = 0;
  bool any = false;
  for (const char* hook : {"input", "output"}) {
    // The chain lists the counting rule, then the dropping one.
    const std::string listing =
        Output(fmt::format("ip netns exec {} nft list chain inet fedec_loss {}", ns_, hook));
    const size_t first = listing.find("counter packets ");
    if (first == std::string::npos) continue;
    const size_t second = listing.find("counter packets ", first + 1);
    if (second == std::string::npos) continue;
    seen += std::strtol(listing.c_str() + first + 16, nullptr, 10);
    dropped += std::strtol(listing.c_str() + second + 16, nullptr, 10);
    any = true;
  }
  if (!any) return "";
  return fmt::format("dropped {} of {} packets ({:.1f} %)", dropped, seen,
                     seen > 0 ? 100.0 * dropped / seen : 0.0);
}

bool EnterNetworkNamespace(int fd) { return setns(fd, CLONE_NEWNET) == 0; }

}  // namespace fedec::testing
