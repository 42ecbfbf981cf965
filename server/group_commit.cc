#include "server/group_commit.h"

#include <algorithm>
#include <set>
#include <utility>

namespace fedec::server {
namespace {

using SteadyClock = std::chrono::steady_clock;

double SecondsBetween(SteadyClock::time_point a, SteadyClock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

StatusOr<int64_t> GroupCommitter::Begin(const UploadManifest& manifest) {
  Op op;
  op.kind = Kind::kBegin;
  op.manifest = &manifest;
  op.chunk.round = manifest.round;
  op.chunk.robot_id = manifest.robot_id;
  Submit(op);
  return std::move(op.result);
}

StatusOr<int64_t> GroupCommitter::Append(int64_t round, std::string_view robot_id,
                                         int64_t offset, std::string_view bytes) {
  Op op;
  op.kind = Kind::kAppend;
  op.chunk = {round, robot_id, offset, bytes};
  Submit(op);
  return std::move(op.result);
}

Status GroupCommitter::Commit(int64_t round, std::string_view robot_id) {
  Op op;
  op.kind = Kind::kCommit;
  op.chunk.round = round;
  op.chunk.robot_id = robot_id;
  Submit(op);
  return op.result.status();
}

GroupCommitStats GroupCommitter::stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stats_;
}

size_t GroupCommitter::pending() const {
  std::lock_guard<std::mutex> lock(mu_);
  return queue_.size();
}

void GroupCommitter::Submit(Op& op) {
  op.submitted = SteadyClock::now();
  std::unique_lock<std::mutex> lock(mu_);
  queue_.push_back(&op);
  while (true) {
    cv_.wait(lock, [&] { return op.done || !leading_; });
    if (op.done) return;
    leading_ = true;
    std::vector<Op*> batch = TakeBatch();
    const SteadyClock::time_point started = SteadyClock::now();
    lock.unlock();
    Run(batch);
    const SteadyClock::time_point finished = SteadyClock::now();
    lock.lock();
    ++stats_.batches;
    stats_.operations += batch.size();
    stats_.max_batch = std::max<uint64_t>(stats_.max_batch, batch.size());
    for (Op* o : batch) {
      stats_.queued_s += SecondsBetween(o->submitted, started);
      stats_.completed_s += SecondsBetween(o->submitted, finished);
      o->done = true;
    }
    leading_ = false;
    cv_.notify_all();
  }
}

std::vector<GroupCommitter::Op*> GroupCommitter::TakeBatch() {
  std::vector<Op*> batch;
  std::set<std::pair<int64_t, std::string_view>> uploads;
  for (auto it = queue_.begin(); it != queue_.end();) {
    if (uploads.insert({(*it)->chunk.round, (*it)->chunk.robot_id}).second) {
      batch.push_back(*it);
      it = queue_.erase(it);
    } else {
      ++it;  // A second step of an upload already in this batch: the next batch's.
    }
  }
  return batch;
}

void GroupCommitter::Run(const std::vector<Op*>& batch) {
  std::vector<Op*> begins, appends, commits;
  std::vector<UploadManifest> manifests;
  std::vector<StateStore::ChunkWrite> chunks;
  std::vector<StateStore::UploadKey> keys;
  for (Op* o : batch) {
    switch (o->kind) {
      case Kind::kBegin:
        begins.push_back(o);
        manifests.push_back(*o->manifest);
        break;
      case Kind::kAppend:
        appends.push_back(o);
        chunks.push_back(o->chunk);
        break;
      case Kind::kCommit:
        commits.push_back(o);
        keys.push_back({o->chunk.round, o->chunk.robot_id});
        break;
    }
  }
  std::lock_guard<std::mutex> store_lock(*store_mu_);
  if (!begins.empty()) {
    std::vector<StatusOr<int64_t>> r = store_->BeginUploads(manifests);
    for (size_t i = 0; i < begins.size(); ++i) begins[i]->result = std::move(r[i]);
  }
  if (!appends.empty()) {
    std::vector<StatusOr<int64_t>> r = store_->AppendChunks(chunks);
    for (size_t i = 0; i < appends.size(); ++i) appends[i]->result = std::move(r[i]);
  }
  if (!commits.empty()) {
    std::vector<Status> r = store_->CommitUploads(keys);
    for (size_t i = 0; i < commits.size(); ++i) {
      commits[i]->result = r[i].ok() ? StatusOr<int64_t>(int64_t{0}) : StatusOr<int64_t>(r[i]);
    }
  }
}

}  // namespace fedec::server
