#include "tests/server/power_loss_sim.h"

#include <dirent.h>
#include <sys/stat.h>

#include <utility>

#include "common/base/check.h"
#include "common/base/files.h"
#include "fmt/format.h"

namespace fedec::testing {
namespace {

ino_t InodeOf(const std::string& path) {
  struct stat st;
  CHECK(::lstat(path.c_str(), &st) == 0) << "power-loss simulator: stat of " << path;
  return st.st_ino;
}

}  // namespace

PowerLossSimulator::PowerLossSimulator(std::string root, std::function<int64_t()> ack_count)
    : root_(std::move(root)), ack_count_(std::move(ack_count)) {
  root_ino_ = InodeOf(root_);
  durable_[root_ino_].is_dir = true;
}

void PowerLossSimulator::Capture(const std::string& why) {
  images_.push_back({durable_, ack_count_ ? ack_count_() : 0, why});
}

void PowerLossSimulator::FileSynced(const std::string& path) {
  Capture("file " + path);
  StatusOr<std::string> contents = base::ReadFile(path);
  CHECK(contents.ok()) << "power-loss simulator: " << contents.status().ToString();
  Node& node = durable_[InodeOf(path)];
  node.is_dir = false;
  node.data = std::make_shared<const std::string>(std::move(*contents));
}

void PowerLossSimulator::DirectorySynced(const std::string& dir) {
  Capture("dir " + dir);
  std::map<std::string, ino_t> entries;
  DIR* d = ::opendir(dir.c_str());
  CHECK(d != nullptr) << "power-loss simulator: opening directory " << dir;
  while (const struct dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name == "." || name == "..") continue;
    const std::string path = base::JoinPath(dir, name);
    struct stat st;
    CHECK(::lstat(path.c_str(), &st) == 0) << "power-loss simulator: stat of " << path;
    entries[name] = st.st_ino;
    // A name made durable points to an inode that exists from then on, with whatever
    // data (files) or entries (directories) its own syncs made durable: none yet if it
    // is new.
    Node& child = durable_[st.st_ino];
    child.is_dir = S_ISDIR(st.st_mode);
  }
  ::closedir(d);
  Node& node = durable_[InodeOf(dir)];
  node.is_dir = true;
  node.entries = std::move(entries);
}

Status PowerLossSimulator::Materialize(const Image& image, const std::string& out) const {
  RETURN_IF_ERROR(base::MakeDirectories(out, 0700));
  return MaterializeDir(image, root_ino_, out);
}

Status PowerLossSimulator::MaterializeDir(const Image& image, ino_t dir,
                                          const std::string& out) const {
  const auto it = image.nodes.find(dir);
  if (it == image.nodes.end()) return OkStatus();
  for (const auto& [name, ino] : it->second.entries) {
    const std::string path = base::JoinPath(out, name);
    const auto child = image.nodes.find(ino);
    CHECK(child != image.nodes.end()) << "power-loss simulator: no node for " << path;
    if (child->second.is_dir) {
      RETURN_IF_ERROR(base::MakeDirectories(path, 0700));
      RETURN_IF_ERROR(MaterializeDir(image, ino, path));
      continue;
    }
    const std::string empty;
    const std::string& data = child->second.data ? *child->second.data : empty;
    RETURN_IF_ERROR(base::WriteFileAtomically(path, data, 0600));
  }
  return OkStatus();
}

}  // namespace fedec::testing
