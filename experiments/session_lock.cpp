#include "experiments/session_lock.hpp"

#include "core/error.hpp"
#include "core/rng.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <cerrno>
#include <cstring>
#include <utility>

namespace apparatus::experiments {
namespace fs = std::filesystem;

SessionLock::~SessionLock() {
  release();
}

SessionLock::SessionLock(SessionLock&& other) noexcept : m_fd(std::exchange(other.m_fd, -1)) {}

SessionLock& SessionLock::operator=(SessionLock&& other) noexcept {
  if (this != &other) {
    release();
    m_fd = std::exchange(other.m_fd, -1);
  }
  return *this;
}

void SessionLock::release() {
  // Closing the only descriptor of the open file description drops its OFD lock.
  if (m_fd >= 0) ::close(std::exchange(m_fd, -1));
}

fs::path SessionLock::lockFile(const fs::path& database) {
  return fs::path(database.string() + ".lock");
}

SessionLock SessionLock::acquire(const fs::path& database, const std::string& participant,
                                 const std::string& protocolName) {
  const fs::path file = lockFile(database);
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (fd < 0) {
    const int err = errno;
    throw core::Error(err == ENOENT || err == ENOTDIR ? "store.cannot-open" : "store.unwritable",
                      fmt::format("cannot open the session lock file: {}", std::strerror(err)),
                      core::FileLoc{file.string()},
                      "the folder of the study database must be writable by you");
  }
  SessionLock lock;
  lock.m_fd = fd;

  // One byte per (participant, protocol); the NUL keeps ("ab", "c") apart from ("a", "bc").
  const std::uint64_t key = core::hash64(participant + '\0' + protocolName);
  struct flock range {};
  range.l_type = F_WRLCK;
  range.l_whence = SEEK_SET;
  range.l_start = off_t(key >> 2);  // below 2^62: a valid, positive offset
  range.l_len = 1;
  if (::fcntl(fd, F_OFD_SETLK, &range) == 0) return lock;
  const int err = errno;
  if (err == EAGAIN || err == EACCES)
    throw core::Error(
        "session.in-use",
        fmt::format("participant {} has a session of '{}' running in another apparatus process "
                    "on this database",
                    participant, protocolName),
        core::FileLoc{database.string()},
        "two runs of one session would show the same trials twice: let the other run finish, or "
        "end it (Escape); then run this command again to resume. A run that crashed or was "
        "killed holds no lock.");
  throw core::Error("store.io", fmt::format("cannot lock the session: {}", std::strerror(err)),
                    core::FileLoc{file.string()},
                    "keep study databases on a local disk (file locks may not work on network "
                    "shares)");
}

}  // namespace apparatus::experiments
