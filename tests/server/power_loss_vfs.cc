#include "tests/server/power_loss_vfs.h"

#include <cstring>
#include <new>
#include <string>

#include "common/base/check.h"
#include "common/base/files.h"

namespace fedec::testing {
namespace {

// The wrapper's file: our header, then the real VFS's file in the same allocation.
struct File {
  sqlite3_file base;  // First: SQLite sees a File* as a sqlite3_file*.
  sqlite3_file* real;
  const char* path;   // Valid until xClose (SQLite's guarantee); null for temp files.
  bool dir_sync_pending;
  SyncReportingVfs* owner;
};

constexpr size_t kHeaderBytes = (sizeof(File) + 7) & ~size_t{7};

File* Wrap(sqlite3_file* f) { return reinterpret_cast<File*>(f); }
sqlite3_file* Real(sqlite3_file* f) { return Wrap(f)->real; }

int Close(sqlite3_file* f) {
  sqlite3_file* real = Real(f);
  return real->pMethods ? real->pMethods->xClose(real) : SQLITE_OK;
}
int Read(sqlite3_file* f, void* out, int n, sqlite3_int64 off) {
  return Real(f)->pMethods->xRead(Real(f), out, n, off);
}
int Write(sqlite3_file* f, const void* in, int n, sqlite3_int64 off) {
  return Real(f)->pMethods->xWrite(Real(f), in, n, off);
}
int Truncate(sqlite3_file* f, sqlite3_int64 size) {
  return Real(f)->pMethods->xTruncate(Real(f), size);
}
int Sync(sqlite3_file* f, int flags) {
  const int rc = Real(f)->pMethods->xSync(Real(f), flags);
  File* w = Wrap(f);
  if (rc != SQLITE_OK || w->path == nullptr) return rc;
  base::SyncObserver* observer = w->owner->observer();
  observer->FileSynced(w->path);
  if (w->dir_sync_pending) {
    observer->DirectorySynced(base::DirName(w->path));
    w->dir_sync_pending = false;
  }
  return rc;
}
int FileSize(sqlite3_file* f, sqlite3_int64* size) {
  return Real(f)->pMethods->xFileSize(Real(f), size);
}
int Lock(sqlite3_file* f, int level) { return Real(f)->pMethods->xLock(Real(f), level); }
int Unlock(sqlite3_file* f, int level) { return Real(f)->pMethods->xUnlock(Real(f), level); }
int CheckReservedLock(sqlite3_file* f, int* out) {
  return Real(f)->pMethods->xCheckReservedLock(Real(f), out);
}
int FileControl(sqlite3_file* f, int op, void* arg) {
  return Real(f)->pMethods->xFileControl(Real(f), op, arg);
}
int SectorSize(sqlite3_file* f) { return Real(f)->pMethods->xSectorSize(Real(f)); }
int DeviceCharacteristics(sqlite3_file* f) {
  return Real(f)->pMethods->xDeviceCharacteristics(Real(f));
}
int ShmMap(sqlite3_file* f, int region, int size, int extend, void volatile** out) {
  return Real(f)->pMethods->xShmMap(Real(f), region, size, extend, out);
}
int ShmLock(sqlite3_file* f, int offset, int n, int flags) {
  return Real(f)->pMethods->xShmLock(Real(f), offset, n, flags);
}
void ShmBarrier(sqlite3_file* f) { Real(f)->pMethods->xShmBarrier(Real(f)); }
int ShmUnmap(sqlite3_file* f, int delete_flag) {
  return Real(f)->pMethods->xShmUnmap(Real(f), delete_flag);
}
int Fetch(sqlite3_file* f, sqlite3_int64 off, int n, void** out) {
  return Real(f)->pMethods->xFetch(Real(f), off, n, out);
}
int Unfetch(sqlite3_file* f, sqlite3_int64 off, void* p) {
  return Real(f)->pMethods->xUnfetch(Real(f), off, p);
}

const sqlite3_io_methods kMethods = {
    3,         Close,      Read,   Write,       Truncate, Sync,     FileSize,
    Lock,      Unlock,     CheckReservedLock,   FileControl,        SectorSize,
    DeviceCharacteristics, ShmMap, ShmLock,     ShmBarrier,         ShmUnmap,
    Fetch,     Unfetch};

SyncReportingVfs* Owner(sqlite3_vfs* vfs) { return static_cast<SyncReportingVfs*>(vfs->pAppData); }

int Open(sqlite3_vfs* vfs, const char* name, sqlite3_file* f, int flags, int* out_flags) {
  SyncReportingVfs* owner = Owner(vfs);
  File* w = Wrap(f);
  w->real = reinterpret_cast<sqlite3_file*>(reinterpret_cast<char*>(f) + kHeaderBytes);
  w->path = name;
  w->owner = owner;
  // The unix VFS's rule (os_unix.c, unixOpen): a journal or WAL opened with CREATE gets
  // its directory fsynced at its first sync.
  const int type = flags & 0x0FFF00;
  w->dir_sync_pending = (flags & SQLITE_OPEN_CREATE) &&
                        (type == SQLITE_OPEN_MAIN_JOURNAL || type == SQLITE_OPEN_SUPER_JOURNAL ||
                         type == SQLITE_OPEN_WAL);
  const int rc = owner->real()->xOpen(owner->real(), name, w->real, flags, out_flags);
  f->pMethods = w->real->pMethods ? &kMethods : nullptr;
  return rc;
}

int Delete(sqlite3_vfs* vfs, const char* name, int sync_dir) {
  SyncReportingVfs* owner = Owner(vfs);
  const int rc = owner->real()->xDelete(owner->real(), name, sync_dir);
  if (rc == SQLITE_OK && sync_dir) owner->observer()->DirectorySynced(base::DirName(name));
  return rc;
}

// The remaining VFS methods are given our vfs; forward them to the real one.
int Access(sqlite3_vfs* vfs, const char* name, int flags, int* out) {
  return Owner(vfs)->real()->xAccess(Owner(vfs)->real(), name, flags, out);
}
int FullPathname(sqlite3_vfs* vfs, const char* name, int n, char* out) {
  return Owner(vfs)->real()->xFullPathname(Owner(vfs)->real(), name, n, out);
}
int Randomness(sqlite3_vfs* vfs, int n, char* out) {
  return Owner(vfs)->real()->xRandomness(Owner(vfs)->real(), n, out);
}
int Sleep(sqlite3_vfs* vfs, int us) { return Owner(vfs)->real()->xSleep(Owner(vfs)->real(), us); }
int CurrentTime(sqlite3_vfs* vfs, double* out) {
  return Owner(vfs)->real()->xCurrentTime(Owner(vfs)->real(), out);
}
int GetLastError(sqlite3_vfs* vfs, int n, char* out) {
  return Owner(vfs)->real()->xGetLastError(Owner(vfs)->real(), n, out);
}
int CurrentTimeInt64(sqlite3_vfs* vfs, sqlite3_int64* out) {
  return Owner(vfs)->real()->xCurrentTimeInt64(Owner(vfs)->real(), out);
}

}  // namespace

SyncReportingVfs::SyncReportingVfs(base::SyncObserver* observer)
    : observer_(observer), real_(sqlite3_vfs_find(nullptr)) {
  CHECK(real_ != nullptr) << "no default SQLite VFS";
  std::memset(&vfs_, 0, sizeof(vfs_));
  vfs_.iVersion = 2;
  vfs_.szOsFile = static_cast<int>(kHeaderBytes) + real_->szOsFile;
  vfs_.mxPathname = real_->mxPathname;
  vfs_.zName = "fedec-sync-reporting";
  vfs_.pAppData = this;
  vfs_.xOpen = Open;
  vfs_.xDelete = Delete;
  vfs_.xAccess = Access;
  vfs_.xFullPathname = FullPathname;
  vfs_.xRandomness = Randomness;
  vfs_.xSleep = Sleep;
  vfs_.xCurrentTime = CurrentTime;
  vfs_.xGetLastError = GetLastError;
  vfs_.xCurrentTimeInt64 = CurrentTimeInt64;
  CHECK(sqlite3_vfs_register(&vfs_, /*makeDflt=*/1) == SQLITE_OK);
}

SyncReportingVfs::~SyncReportingVfs() {
  sqlite3_vfs_register(real_, /*makeDflt=*/1);
  sqlite3_vfs_unregister(&vfs_);
}

}  // namespace fedec::testing
