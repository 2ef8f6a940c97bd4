#include "core/file_io.hpp"

#include "core/error.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

namespace apparatus::core {
namespace fs = std::filesystem;

[[noreturn]] void failWrite(const fs::path& path, int e) {
  switch (e) {
    case ENOSPC:
    case EDQUOT:
    case EFBIG:
      throw Error("file.disk-full",
                  fmt::format("cannot write: {} (no space left on the device)", std::strerror(e)),
                  FileLoc{path.string()}, "free some space or choose another output folder");
    case EACCES:
    case EPERM:
    case EROFS:
      throw Error("file.permission", fmt::format("cannot write: {}", std::strerror(e)),
                  FileLoc{path.string()}, "check the folder's permissions or choose another one");
    default:
      throw Error("file.write", fmt::format("cannot write: {}", std::strerror(e)),
                  FileLoc{path.string()});
  }
}

std::string readFile(const fs::path& path, std::size_t maxBytes) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    int e = errno;
    if (e == ENOENT) failFile(path, "file.not-found", "file does not exist");
    failFile(path, "file.read", "cannot open: {}", std::strerror(e));
  }
  std::string data;
  char buffer[1 << 16];
  for (;;) {
    ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      int e = errno;
      ::close(fd);
      if (e == EISDIR) failFile(path, "file.read", "is a folder, not a file");
      failFile(path, "file.read", "cannot read: {}", std::strerror(e));
    }
    if (n == 0) break;
    if (data.size() + std::size_t(n) > maxBytes) {
      ::close(fd);
      failFile(path, "file.too-large", "file is larger than the limit of {} bytes", maxBytes);
    }
    data.append(buffer, std::size_t(n));
  }
  ::close(fd);
  return data;
}

static void syncFolder(const fs::path& dir) {
  int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

static fs::path temporaryName(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  fs::path name = "." + target.filename().string() +
                  fmt::format(".tmp-{}-{}", ::getpid(), counter.fetch_add(1));
  return target.parent_path() / name;
}

static void fsyncPath(const fs::path& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) failWrite(path, errno);
  if (::fsync(fd) != 0) {
    int e = errno;
    ::close(fd);
    failWrite(path, e);
  }
  ::close(fd);
}

void writeFileAtomic(const fs::path& path, std::string_view bytes) {
  fs::path temp = temporaryName(path);
  int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) failWrite(path, errno);
  std::size_t done = 0;
  while (done < bytes.size()) {
    ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      int e = errno;
      ::close(fd);
      ::unlink(temp.c_str());
      failWrite(path, e);
    }
    done += std::size_t(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    int e = errno;
    ::unlink(temp.c_str());
    failWrite(path, e);
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    int e = errno;
    ::unlink(temp.c_str());
    failWrite(path, e);
  }
  syncFolder(path.parent_path());
}

AtomicFile::AtomicFile(fs::path target)
    : m_target(std::move(target)), m_temp(temporaryName(m_target)) {}

AtomicFile::~AtomicFile() {
  if (!m_committed) {
    std::error_code ignored;
    fs::remove(m_temp, ignored);
  }
}

void AtomicFile::commit() {
  fsyncPath(m_temp);
  if (::rename(m_temp.c_str(), m_target.c_str()) != 0) failWrite(m_target, errno);
  m_committed = true;
  syncFolder(m_target.parent_path());
}

void createDirectories(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) failWrite(dir, ec.value());
}

}  // namespace apparatus::core
