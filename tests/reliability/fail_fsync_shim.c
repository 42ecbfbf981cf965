/* fail_fsync_shim: an LD_PRELOAD library for the disk-fault tests (RELIABILITY.md C8).
 * While the file named by FEDEC_FAIL_FSYNC_FILE exists, fsync and fdatasync fail with EIO;
 * otherwise (and when the variable is unset) they are the libc calls. The test creates
 * the file at the moment the disk should start failing. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdlib.h>
#include <unistd.h>

static int ShouldFail(void) {
  const char* trigger = getenv("FEDEC_FAIL_FSYNC_FILE");
  return trigger != NULL && access(trigger, F_OK) == 0;
}

int fsync(int fd) {
  static int (*real)(int) = NULL;
  if (ShouldFail()) {
    errno = EIO;
    return -1;
  }
  if (real == NULL) real = (int (*)(int))dlsym(RTLD_NEXT, "fsync");
  return real(fd);
}

int fdatasync(int fd) {
  static int (*real)(int) = NULL;
  if (ShouldFail()) {
    errno = EIO;
    return -1;
  }
  if (real == NULL) real = (int (*)(int))dlsym(RTLD_NEXT, "fdatasync");
  return real(fd);
}
