// The tcp FederationLink: a real fedec-server process on loopback (started per run with
// the run's state folder, a fresh key file and a free port, stopped with SIGTERM), and
// robots that connect as fedec-robot does: proto::ClientSession (handshake, encrypted
// frames, the uplink throttle) and proto::SendUpload for the chunked upload, then
// MODEL_REQUEST on a new connection for the round's result, and JOIN.
//
// FedAvg over tcp is fedec-server with an eps above every distance (one cluster of every
// robot); see experiment_fl.cc.
//
// Thread-safety: one thread at a time.
#ifndef FEDEC_TOOLS_EXPERIMENT_TCP_LINK_H_
#define FEDEC_TOOLS_EXPERIMENT_TCP_LINK_H_

#include <memory>
#include <string>
#include <vector>

#include "common/base/statusor.h"
#include "server/server_config.h"
#include "tools/experiment/federation_link.h"

namespace fedec::experiment {

struct TcpLinkOptions {
  std::string server_binary;  // Empty: next to this executable (see FindServerBinary).
  double upload_mbps = 12;
  std::vector<std::string> robot_ids;  // Every robot that will connect (keys are issued).
};

// Starts the server for `config` (its state_dir and the flags of DESIGN.md §3; listen
// and keys are chosen here) and waits until it accepts connections.
StatusOr<std::unique_ptr<FederationLink>> MakeTcpLink(const server::ServerConfig& config,
                                                      const TcpLinkOptions& options);

// fedec-server beside /proc/self/exe (installed) or at ../../server/ (the build tree).
StatusOr<std::string> FindServerBinary();

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_TCP_LINK_H_
