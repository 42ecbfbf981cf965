// TbfNamespace: the kernel's shaper as a reference for the application's throttle: a
// testing::VethNamespace (tests/support/veth_namespace.h) whose host end 10.213.7.1/30 is shaped
// by `tc qdisc add dev <host end> root tbf rate R mbit burst 32kbit latency 400ms`, the
// namespace end at 10.213.7.2/30. A server run in the namespace (setns on fd()) and a
// client connecting to 10.213.7.2 from the host send through the shaper. Needs root and
// iproute2; error() says why it could not be made. Destruction removes everything.
//
// Thread-safety: not thread-safe; one per process at a time.
#ifndef FEDEC_TOOLS_BENCH_UPLOAD_TBF_NAMESPACE_H_
#define FEDEC_TOOLS_BENCH_UPLOAD_TBF_NAMESPACE_H_

#include <string>

#include "tests/support/veth_namespace.h"

namespace fedec::bench_upload {

inline constexpr char kTbfNamespaceAddress[] = "10.213.7.2";

class TbfNamespace : public testing::VethNamespace {
 public:
  explicit TbfNamespace(double rate_mbps)
      : VethNamespace({.subnet = "10.213.7", .tbf_rate_mbps = rate_mbps}) {}

  // Why the shaper cannot run here (empty when it can): not root, no iproute2.
  static std::string WhyUnavailable() { return VethNamespace::WhyUnavailable(); }
};

}  // namespace fedec::bench_upload

#endif  // FEDEC_TOOLS_BENCH_UPLOAD_TBF_NAMESPACE_H_
