// Files: whole-file reads and crash-safe whole-file writes.
//
// WriteFileAtomically gives the durability contract the server's ACKs rest on: when it
// returns OK the new contents are on stable storage under `path`, and a crash at any
// point leaves either the old file or the new one, never a mix. It writes a temporary
// file in the same directory, fsyncs it, renames it over `path` and fsyncs the
// directory. An fsync failure is reported as DATA_LOSS: after a failed fsync the page
// cache may have dropped the data, so callers must not retry and carry on as if nothing
// happened (they fail stop).
//
// Thread-safety: the functions are thread-safe; concurrent atomic writes to the same
// path leave one of the contents in place.
#ifndef FEDEC_COMMON_BASE_FILES_H_
#define FEDEC_COMMON_BASE_FILES_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "common/base/status.h"
#include "common/base/statusor.h"

namespace fedec::base {

// Reads the whole file. Errors name the path.
StatusOr<std::string> ReadFile(const std::string& path);

// Reads the whole file, refusing files larger than max_bytes (RESOURCE_EXHAUSTED) before
// reading them, so that a bad path cannot make the caller allocate without bound.
StatusOr<std::string> ReadFileCapped(const std::string& path, uint64_t max_bytes);

// Replaces `path` with `contents` durably (see the header comment). `mode` is the
// permission of the new file (0600 for secrets).
Status WriteFileAtomically(const std::string& path, std::string_view contents,
                           uint32_t mode = 0644);

// fsyncs a directory so that renames and creations inside it are durable.
Status FsyncDirectory(const std::string& dir);

// Creates `dir` and its missing parents with `mode`; OK if it already exists as a
// directory.
Status MakeDirectories(const std::string& dir, uint32_t mode = 0755);

// True if `path` names an existing file or directory.
bool PathExists(const std::string& path);

// The directory part of `path` ("." when there is none).
std::string DirName(const std::string& path);

// `dir` + "/" + `name`, without doubling the slash.
std::string JoinPath(std::string_view dir, std::string_view name);

}  // namespace fedec::base

#endif  // FEDEC_COMMON_BASE_FILES_H_
