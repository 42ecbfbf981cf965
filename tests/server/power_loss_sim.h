// PowerLossSimulator: the disk image a machine would hold if it lost power at a given
// moment, kept from SyncObserver events (RELIABILITY.md C3, the idea of SQLite's test6
// crash VFS): whatever was not fsynced is gone.
//
// The model is the strictest POSIX reading, by inode:
//   - a file's data survives as it was at the file's last fsync/fdatasync (empty if it
//     never had one);
//   - a directory's entries (creations, renames, deletions) survive as they were at the
//     directory's last fsync; a file whose data was synced but whose name was never
//     synced into a directory is lost; a rename not followed by a directory fsync leaves
//     the old name.
// The observed tree is the real one under `root` (the code under test works on real
// files; the simulator stats and reads them at each event). Before it applies each event
// it captures the image as it stands then, with the number of acknowledgements the
// caller had given so far: a power cut just before that fsync finds exactly that image
// and owes exactly those acknowledgements, and no other moment gives a different image.
//
// Inodes are told apart by number, so `root` should be on a file system that does not
// reuse numbers quickly (tmpfs, /dev/shm).
//
// Thread-safety: not thread-safe; the code under test must sync from one thread.
#ifndef FEDEC_TESTS_SERVER_POWER_LOSS_SIM_H_
#define FEDEC_TESTS_SERVER_POWER_LOSS_SIM_H_

#include <sys/types.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/base/status.h"
#include "common/base/sync_observer.h"

namespace fedec::testing {

class PowerLossSimulator : public base::SyncObserver {
 public:
  // One durable inode.
  struct Node {
    bool is_dir = false;
    std::shared_ptr<const std::string> data;  // Files: contents at the last sync.
    std::map<std::string, ino_t> entries;     // Directories: names at the last sync.
  };
  struct Image {
    std::map<ino_t, Node> nodes;
    int64_t acks = 0;   // How many acknowledgements the caller had given by then.
    std::string event;  // The fsync that came next, e.g. "dir /x/uploads".
  };

  // `root` must exist and be empty; it starts durable and empty. `ack_count` is asked,
  // at each capture, how many acknowledgements the code under test had given.
  PowerLossSimulator(std::string root, std::function<int64_t()> ack_count);

  void FileSynced(const std::string& path) override;
  void DirectorySynced(const std::string& dir) override;

  // Captures the image of "power lost now" (also done before every event).
  void Capture(const std::string& why);
  const std::vector<Image>& images() const { return images_; }

  // Writes `image` as a fresh tree at `out` (created if missing, expected empty).
  Status Materialize(const Image& image, const std::string& out) const;

 private:
  Status MaterializeDir(const Image& image, ino_t dir, const std::string& out) const;

  std::string root_;
  ino_t root_ino_ = 0;
  std::function<int64_t()> ack_count_;
  std::map<ino_t, Node> durable_;
  std::vector<Image> images_;
};

}  // namespace fedec::testing

#endif  // FEDEC_TESTS_SERVER_POWER_LOSS_SIM_H_
