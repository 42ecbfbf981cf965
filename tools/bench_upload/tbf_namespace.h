// TbfNamespace: the kernel's shaper as a reference for the application's throttle: a
// network namespace with a veth pair, the host end at 10.213.7.1/30 shaped by
// `tc qdisc add dev <host end> root tbf rate R mbit burst 32kbit latency 400ms`, the
// namespace end at 10.213.7.2/30. A server run in the namespace (setns on fd()) and a
// client connecting to 10.213.7.2 from the host send through the shaper. Needs root and
// iproute2; error() says why it could not be made. Destruction removes everything.
//
// Thread-safety: not thread-safe; one per process at a time (names derive from the pid).
#ifndef FEDEC_TOOLS_BENCH_UPLOAD_TBF_NAMESPACE_H_
#define FEDEC_TOOLS_BENCH_UPLOAD_TBF_NAMESPACE_H_

#include <string>

namespace fedec::bench_upload {

inline constexpr char kTbfNamespaceAddress[] = "10.213.7.2";

class TbfNamespace {
 public:
  explicit TbfNamespace(double rate_mbps);
  ~TbfNamespace();
  TbfNamespace(const TbfNamespace&) = delete;
  TbfNamespace& operator=(const TbfNamespace&) = delete;

  // Why the shaper cannot run here (empty when it can): not root, no iproute2, a command
  // that failed.
  static std::string WhyUnavailable();
  const std::string& error() const { return error_; }
  int fd() const { return fd_; }

 private:
  std::string ns_, host_if_, ns_if_, error_;
  int fd_ = -1;
};

}  // namespace fedec::bench_upload

#endif  // FEDEC_TOOLS_BENCH_UPLOAD_TBF_NAMESPACE_H_
