#pragma once
// Whole-file writes that never leave a half-written file behind, and the error a failed write
// raises (disk full, quota, file-size limit, read-only folder): distinct from InputError, since
// the case is fine and a rerun with room to write succeeds.
#include <stdexcept>
#include <string>

namespace burden::dem {

/// A file could not be written. The message names the file and the system's reason (errno
/// text, e.g. "No space left on device").
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes `bytes` to path + ".tmp" and renames it over `path`: a reader never sees half a
/// file, and the previous complete file survives a crash or a failed write. Creates parent
/// folders. On failure removes the temporary and throws WriteError.
void write_file_atomic(const std::string& path, const std::string& bytes);

/// Overwrites `path` in place (no temporary): the last resort when the disk is too full for
/// a temporary beside the old file, whose blocks are freed first. Throws WriteError.
void overwrite_file(const std::string& path, const std::string& bytes);

/// Reads a whole file as bytes; throws InputError naming the file when it cannot be read.
std::string read_file_bytes(const std::string& path);

}  // namespace burden::dem
