#include "dem/io/atomic_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dem/core/types.hpp"

namespace burden::dem {

namespace {

[[noreturn]] void throw_write_error(const std::string& file, const std::string& what, int err) {
  throw WriteError(fmt::format("{}: {}: {}", file, what, std::strerror(err)));
}

/// open/write/close with every return checked: a full disk shows as ENOSPC at write() or, on
/// file systems that allocate late, at close(). Returns 0 or the errno of the first failure.
int write_whole_file(const std::string& path, const std::string& bytes, const char** step) {
  *step = "cannot open for writing";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return errno;
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  *step = "write failed";
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;  // a signal (Ctrl-C) arrived mid-write
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      ::close(fd);
      return err;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  *step = "close failed";
  if (::close(fd) != 0) return errno;
  return 0;
}

void create_parent(const std::string& path) {
  const std::filesystem::path target(path);
  if (!target.has_parent_path()) return;
  std::error_code ec;
  std::filesystem::create_directories(target.parent_path(), ec);
  if (ec) throw_write_error(target.parent_path().string(), "cannot create folder", ec.value());
}

}  // namespace

void write_file_atomic(const std::string& path, const std::string& bytes) {
  create_parent(path);
  const std::string tmp = path + ".tmp";
  const char* step = "";
  if (const int err = write_whole_file(tmp, bytes, &step)) {
    ::unlink(tmp.c_str());  // a partial temporary only takes room the next write needs
    throw_write_error(tmp, step, err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw_write_error(path, fmt::format("cannot rename from {}", tmp), err);
  }
}

void overwrite_file(const std::string& path, const std::string& bytes) {
  create_parent(path);
  const char* step = "";
  if (const int err = write_whole_file(path, bytes, &step)) throw_write_error(path, step, err);
}

std::string read_file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(fmt::format("{}: cannot open for reading", path));
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace burden::dem
