#include "tools/bench_upload/tbf_namespace.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>

#include "fmt/format.h"

namespace fedec::bench_upload {

std::string TbfNamespace::WhyUnavailable() {
  if (geteuid() != 0) return "not root";
  if (std::system("ip -V >/dev/null 2>&1") != 0 || std::system("tc -V >/dev/null 2>&1") != 0) {
    return "iproute2 (ip, tc) not installed";
  }
  return "";
}

TbfNamespace::TbfNamespace(double rate_mbps) {
  const int id = static_cast<int>(getpid() % 100000);
  ns_ = fmt::format("fedec-tbf-{}", id);
  host_if_ = fmt::format("fdtb{}a", id);
  ns_if_ = fmt::format("fdtb{}b", id);
  const std::string cmds[] = {
      fmt::format("ip netns add {}", ns_),
      fmt::format("ip link add {} type veth peer name {}", host_if_, ns_if_),
      fmt::format("ip link set {} netns {}", ns_if_, ns_),
      fmt::format("ip addr add 10.213.7.1/30 dev {}", host_if_),
      fmt::format("ip link set {} up", host_if_),
      fmt::format("ip netns exec {} ip addr add {}/30 dev {}", ns_, kTbfNamespaceAddress, ns_if_),
      fmt::format("ip netns exec {} ip link set {} up", ns_, ns_if_),
      fmt::format("ip netns exec {} ip link set lo up", ns_),
      fmt::format("tc qdisc add dev {} root tbf rate {}mbit burst 32kbit latency 400ms", host_if_,
                  rate_mbps)};
  for (const std::string& c : cmds) {
    if (std::system((c + " >/dev/null 2>&1").c_str()) != 0) {
      error_ = "'" + c + "' failed";
      return;
    }
  }
  fd_ = open(("/var/run/netns/" + ns_).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) error_ = "cannot open /var/run/netns/" + ns_;
}

TbfNamespace::~TbfNamespace() {
  if (fd_ >= 0) close(fd_);
  (void)std::system(fmt::format("ip link del {} >/dev/null 2>&1", host_if_).c_str());
  (void)std::system(fmt::format("ip netns del {} >/dev/null 2>&1", ns_).c_str());
}

}  // namespace fedec::bench_upload
