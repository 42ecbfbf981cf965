// SyncReportingVfs: while alive, SQLite's default VFS is one that wraps the built-in
// default ("unix") and tells a base::SyncObserver about every file SQLite fsyncs and
// every directory it fsyncs, so that the power-loss simulator (power_loss_sim.h) sees
// the database's durability as well as the StateStore's own files.
//
// It mirrors the unix VFS's own rules: xSync makes the file's data durable, and the
// first xSync of a journal or WAL file that SQLite created also fsyncs its directory;
// xDelete with syncDir fsyncs the directory. Everything else passes through.
//
// Thread-safety: construct and destroy with no SQLite connection open; while alive, one
// thread at a time may use connections (the observer is not locked).
#ifndef FEDEC_TESTS_SERVER_POWER_LOSS_VFS_H_
#define FEDEC_TESTS_SERVER_POWER_LOSS_VFS_H_

#include <sqlite3.h>

#include "common/base/sync_observer.h"

namespace fedec::testing {

class SyncReportingVfs {
 public:
  explicit SyncReportingVfs(base::SyncObserver* observer);
  ~SyncReportingVfs();
  SyncReportingVfs(const SyncReportingVfs&) = delete;
  SyncReportingVfs& operator=(const SyncReportingVfs&) = delete;

  base::SyncObserver* observer() const { return observer_; }
  sqlite3_vfs* real() const { return real_; }

 private:
  base::SyncObserver* observer_;
  sqlite3_vfs* real_;
  sqlite3_vfs vfs_;
};

}  // namespace fedec::testing

#endif  // FEDEC_TESTS_SERVER_POWER_LOSS_VFS_H_
