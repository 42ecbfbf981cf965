// VethNamespace: a network namespace joined to the host by a veth pair, the conditions
// of a bad link made by the kernel rather than simulated: optionally the host end (or,
// with shape_ns_end, the namespace end) shaped by `tc qdisc add dev <end> root tbf rate
// R mbit burst 32kbit latency 400ms`, and optionally packet loss by nftables inside the
// namespace, on both its input and output hooks (`numgen random mod 10000 < N drop`,
// N = drop_percent x 100: this kernel has no netem), with GSO off on both ends
// (gso_max_segs 1) so that each packet the rule sees is one MTU-sized packet on the wire.
// Addresses: the host end <subnet>.1/30, the namespace end <subnet>.2/30.
//
// Either side may be the server: a process or thread that enters the namespace (setns on
// fd()) reaches the host at host_address() and is reached at ns_address(). Needs root,
// iproute2, and nft when drop_percent > 0; error() says why it could not be made (CI
// containers often lack CAP_SYS_ADMIN or nft). Destruction removes the veth pair, the
// namespace and with it the nft table.
//
// A process killed before its destructor ran leaves its namespace and veth pair behind,
// and their address would take the route of the next namespace given the same subnet:
// every new VethNamespace first deletes those of processes that are gone (ReapOrphans),
// and refuses a subnet that is still on the host (error() names the address).
//
// Thread-safety: not thread-safe; names derive from the pid and a per-process counter.
#ifndef FEDEC_TESTS_SUPPORT_VETH_NAMESPACE_H_
#define FEDEC_TESTS_SUPPORT_VETH_NAMESPACE_H_

#include <string>

namespace fedec::testing {

struct VethNamespaceOptions {
  std::string subnet = "10.213.7";  // The /30 is <subnet>.0; .1 host end, .2 namespace end.
  double tbf_rate_mbps = 0;         // 0: no shaper.
  bool shape_ns_end = false;        // Shape what leaves the namespace, not what enters it.
  double drop_percent = 0;          // 0: no loss. In [0, 100], resolution 0.01 %.
};

class VethNamespace {
 public:
  explicit VethNamespace(const VethNamespaceOptions& options);
  ~VethNamespace();
  VethNamespace(const VethNamespace&) = delete;
  VethNamespace& operator=(const VethNamespace&) = delete;

  // Why such a namespace cannot be made here (empty when it can): not root, iproute2 or
  // (with `need_nft`) nft not installed.
  static std::string WhyUnavailable(bool need_nft = false);
  // Deletes the namespaces and veth interfaces this class made in processes that no
  // longer exist (their names carry the maker's pid); returns how many. A pid reused
  // since keeps its leftovers until that process is gone too.
  static int ReapOrphans();
  // Empty when the namespace is ready; else the command that failed.
  const std::string& error() const { return error_; }
  // An O_RDONLY descriptor of the namespace for setns(fd, CLONE_NEWNET).
  int fd() const { return fd_; }
  const std::string& name() const { return ns_; }
  std::string host_address() const { return subnet_ + ".1"; }
  std::string ns_address() const { return subnet_ + ".2"; }
  // The nft counters: "dropped D of T packets" over both hooks (empty without loss).
  std::string DropCounters() const;

 private:
  bool RunAll(const std::string* commands, size_t count);

  std::string subnet_, ns_, host_if_, ns_if_, error_;
  int fd_ = -1;
};

// Moves the calling thread into the namespace of `fd` (setns); sockets it creates after
// that live there. False, with errno set, on failure.
bool EnterNetworkNamespace(int fd);

}  // namespace fedec::testing

#endif  // FEDEC_TESTS_SUPPORT_VETH_NAMESPACE_H_
