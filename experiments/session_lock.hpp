// SessionLock: at most one running session per participant and protocol in a study database.
//
// Two `apparatus run` commands for the same participant and protocol would both resume the
// same session and show the same trials; the second commit of a trial would fail. Before it
// looks for an unfinished session, prepareSession takes an exclusive lock for the pair
// (participant, protocol) and keeps it until the session has run; a second process that
// finds the lock taken is refused with Error("session.in-use") before it shows anything.
//
// Mechanism: an open-file-description lock (fcntl F_OFD_SETLK, Linux) on one byte of the file
// FILE.lock beside the database FILE, at an offset given by a 62-bit hash of the pair, so
// different participants (or protocols) never wait for each other. The kernel drops the lock
// when the process ends in any way, SIGKILL and crashes included: a killed session never
// leaves a stale lock behind, and the next `apparatus run` resumes it at once. The lock file
// is empty, created with mode 0600, and may be deleted whenever no session runs.
#pragma once

#include <filesystem>
#include <string>

namespace apparatus::experiments {

class SessionLock {
 public:
  SessionLock() = default;
  ~SessionLock();
  SessionLock(SessionLock&& other) noexcept;
  SessionLock& operator=(SessionLock&& other) noexcept;
  SessionLock(const SessionLock&) = delete;
  SessionLock& operator=(const SessionLock&) = delete;

  // Takes the lock of (participant, protocol) for `database`, without waiting. Throws
  // Error("session.in-use") when another process (or another SessionLock) holds it, and
  // Error("store.unwritable" | "store.cannot-open") when the lock file cannot be opened.
  static SessionLock acquire(const std::filesystem::path& database, const std::string& participant,
                             const std::string& protocolName);

  // The lock file of a database: FILE.lock.
  static std::filesystem::path lockFile(const std::filesystem::path& database);

  bool held() const { return m_fd >= 0; }
  void release();

 private:
  int m_fd = -1;
};

}  // namespace apparatus::experiments
