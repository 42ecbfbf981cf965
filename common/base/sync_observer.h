// SyncObserver: told each time a file's data or a directory's entries have just been made
// durable by an fsync. It is a test seam: a power-loss simulator keeps, from these
// events alone, the image a disk would hold if the machine lost power at that moment
// (everything not fsynced gone: file data not followed by a file fsync, creations,
// renames and deletions not followed by an fsync of their directory), and checks that
// recovery from every such image keeps what was acknowledged (RELIABILITY.md C3,
// tests/server/power_loss_sim.h). Production code passes none: the cost there is one
// null test per fsync.
//
// A caller notifies after the fsync returned OK and before it does anything else, with
// the path it synced; the observer may inspect the file system (stat, read) but must
// not change it.
//
// Thread-safety: implementations say; callers notify from the thread that did the fsync.
#ifndef FEDEC_COMMON_BASE_SYNC_OBSERVER_H_
#define FEDEC_COMMON_BASE_SYNC_OBSERVER_H_

#include <string>

namespace fedec::base {

class SyncObserver {
 public:
  virtual ~SyncObserver() = default;
  // The data of the file at `path`, as it is now, is on stable storage.
  virtual void FileSynced(const std::string& path) = 0;
  // The entries of directory `dir` (names and the files they point to), as they are
  // now, are on stable storage.
  virtual void DirectorySynced(const std::string& dir) = 0;
};

}  // namespace fedec::base

#endif  // FEDEC_COMMON_BASE_SYNC_OBSERVER_H_
