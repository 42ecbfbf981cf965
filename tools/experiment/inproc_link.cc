// The inproc FederationLink: server::Federation called as the server's connection
// threads call it (connection_handler.cc), from one thread.
#include <algorithm>

#include "common/base/clock.h"
#include "common/base/files.h"
#include "fmt/format.h"
#include "server/inproc_upload.h"
#include "server/state_store.h"
#include "tools/experiment/federation_link.h"

namespace fedec::experiment {
namespace {

class InprocLink final : public FederationLink {
 public:
  InprocLink(std::unique_ptr<server::StateStore> store,
             std::unique_ptr<server::Federation> federation)
      : store_(std::move(store)), federation_(std::move(federation)) {}

  StatusOr<uint64_t> Upload(const proto::UploadBegin& begin, const std::string& blob) override {
    return server::UploadInProcess(*federation_, begin, blob);
  }

  StatusOr<proto::ModelMsg> FetchModel(const std::string& robot, uint64_t have_round) override {
    // What the daemon's round thread does once the last upload is in.
    RETURN_IF_ERROR(federation_->CloseRoundIfDue().status());
    return federation_->WaitForModel(robot, have_round, std::chrono::milliseconds(0));
  }

  StatusOr<proto::ModelMsg> Join(const std::string& robot, const proto::Join& join) override {
    return federation_->Join(robot, join);
  }

 private:
  std::unique_ptr<server::StateStore> store_;  // Outlives the federation (declared first).
  std::unique_ptr<server::Federation> federation_;
};

}  // namespace

StatusOr<std::unique_ptr<FederationLink>> MakeInprocLink(server::FederationOptions options,
                                                         const std::string& state_dir) {
  RETURN_IF_ERROR(base::MakeDirectories(state_dir));
  ASSIGN_OR_RETURN(std::unique_ptr<server::StateStore> store, server::StateStore::Open(state_dir));
  ASSIGN_OR_RETURN(
      std::unique_ptr<server::Federation> federation,
      server::Federation::Create(store.get(), std::move(options), base::Clock::Real()));
  return std::unique_ptr<FederationLink>(new InprocLink(std::move(store), std::move(federation)));
}

}  // namespace fedec::experiment
