// FolderArchive: a folder as the .tar.gz a user would make of it (`tar czf`), the
// "compress the dataset and upload that" alternative to a raw rosbag for central learning.
//
// Layout: POSIX ustar (one 512-byte header per directory and regular file, in sorted path
// order, names relative to the folder, each file's bytes padded to 512, then two zero
// blocks), as one gzip stream (zlib, windowBits 15 + 16) at `zlib_level`. Headers carry
// mode 0644 / 0755, uid/gid 0 and mtime 0, so the archive depends only on the contents.
//
// Thread-safety: a function.
#ifndef FEDEC_TOOLS_BENCH_UPLOAD_FOLDER_ARCHIVE_H_
#define FEDEC_TOOLS_BENCH_UPLOAD_FOLDER_ARCHIVE_H_

#include <cstdint>
#include <string>

#include "common/base/statusor.h"

namespace fedec::bench_upload {

struct Archive {
  std::string bytes;       // The .tar.gz.
  uint64_t tar_bytes = 0;  // The tar before gzip.
  uint64_t files = 0;
};

// Errors: the folder cannot be listed or a file read; a relative path over 99 bytes.
StatusOr<Archive> TarGzFolder(const std::string& dir, int zlib_level = 6);

}  // namespace fedec::bench_upload

#endif  // FEDEC_TOOLS_BENCH_UPLOAD_FOLDER_ARCHIVE_H_
