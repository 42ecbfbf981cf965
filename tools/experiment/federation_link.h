// FederationLink: how the experiment's simulated robots reach a Fed-EC server, the same
// three exchanges fedec-robot has with fedec-server: upload an update (UPLOAD_BEGIN and
// its chunks), fetch the result of a round (MODEL_REQUEST -> MODEL), and JOIN. One link
// is one federation with its own durable state, from round 1.
//
//   inproc  the server's server::Federation in this process, over its own StateStore in
//           a scratch folder: the same validation, delta decoding, DBSCAN clustering,
//           stable cluster ids and per-cluster averaging as the daemon, without sockets.
// The tcp transport does not go through a link: it runs the daemons themselves
// (daemon_federation.h).
//
// Thread-safety: one thread at a time.
#ifndef FEDEC_TOOLS_EXPERIMENT_FEDERATION_LINK_H_
#define FEDEC_TOOLS_EXPERIMENT_FEDERATION_LINK_H_

#include <cstdint>
#include <memory>
#include <string>

#include "common/base/statusor.h"
#include "proto_bin/message.h"
#include "server/federation.h"

namespace fedec::experiment {

class FederationLink {
 public:
  virtual ~FederationLink() = default;
  // Uploads `blob` as `begin` describes it; returns the bytes that went to the server
  // (the blob, plus framing and handshake on a real connection).
  virtual StatusOr<uint64_t> Upload(const proto::UploadBegin& begin, const std::string& blob) = 0;
  // The robot's result of the newest closed round after `have_round`. REQUIRES: every
  // robot the federation expects has uploaded for the open round (it closes all-in).
  virtual StatusOr<proto::ModelMsg> FetchModel(const std::string& robot, uint64_t have_round) = 0;
  // A new robot's JOIN: its cluster model, or kNoiseCluster when no cluster is near.
  virtual StatusOr<proto::ModelMsg> Join(const std::string& robot, const proto::Join& join) = 0;
};

// The robot daemon's default upload chunk (robot_config.h chunk_kib = 256).
inline constexpr uint32_t kUploadChunkBytes = 256 * 1024;

// A link to a server::Federation in this process, its state in `state_dir` (created).
StatusOr<std::unique_ptr<FederationLink>> MakeInprocLink(server::FederationOptions options,
                                                         const std::string& state_dir);

}  // namespace fedec::experiment

#endif  // FEDEC_TOOLS_EXPERIMENT_FEDERATION_LINK_H_
