// Tools for tests that run the real CLI with a fault applied: the CLI in a child process
// (as another user, with a file-size limit, with extra environment), started in the background
// or run to the end, and a small tmpfs mount that fills up like a real disk.
#pragma once

#include "support/run_command.hpp"

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <poll.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

namespace apparatus::test {

struct ChildOptions {
  int uid = -1;                 // run as this user (and group); -1: as we are
  long long fileSizeLimit = -1;  // RLIMIT_FSIZE in bytes; -1: none
  std::map<std::string, std::string> env;
};

// A child running the apparatus binary; stdout and stderr go to files read by finish().
class Child {
 public:
  Child(const std::vector<std::string>& args, const ChildOptions& options = {})
      : m_capture("apparatus-child") {
    const std::string outPath = m_capture / "stdout", errPath = m_capture / "stderr";
    if (options.uid >= 0) ::chmod(m_capture.path().c_str(), 0777);
    m_pid = ::fork();
    REQUIRE(m_pid >= 0);
    if (m_pid == 0) {
      int out = ::open(outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
      int err = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
      if (out < 0 || err < 0) _exit(126);
      ::dup2(out, STDOUT_FILENO);
      ::dup2(err, STDERR_FILENO);
      for (const auto& [key, value] : options.env) ::setenv(key.c_str(), value.c_str(), 1);
      ::setenv("APPARATUS_PROGRESS", "off", 1);
      if (options.fileSizeLimit >= 0) {
        ::signal(SIGXFSZ, SIG_IGN);  // stays ignored across exec: writes fail with EFBIG
        rlimit limit{rlim_t(options.fileSizeLimit), rlim_t(options.fileSizeLimit)};
        if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) _exit(125);
      }
      if (options.uid >= 0 &&
          (::setgid(gid_t(options.uid)) != 0 || ::setuid(uid_t(options.uid)) != 0))
        _exit(125);
      test::execOrExit(APPARATUS_BINARY, args);
    }
  }
  ~Child() {
    if (m_pid > 0) {
      ::kill(m_pid, SIGKILL);
      ::waitpid(m_pid, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return m_pid; }
  // What the child has written to stdout so far.
  std::string out() const { return slurp(m_capture / "stdout"); }
  // Waits (up to `seconds`) until stdout contains `text`; false when it did not appear.
  bool waitForOutput(const std::string& text, double seconds = 30) const {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
      if (out().find(text) != std::string::npos) return true;
      int status = 0;
      if (::waitpid(m_pid, &status, WNOHANG) == m_pid) {
        // Ended: keep its status for finish().
        m_ended = true;
        m_status = status;
        return out().find(text) != std::string::npos;
      }
      ::poll(nullptr, 0, 5);
    }
    return false;
  }
  void kill(int signal = SIGKILL) const { ::kill(m_pid, signal); }
  // Waits for the end; exit code (128 + signal when killed) with both outputs.
  CommandResult finish() {
    int status = m_status;
    if (!m_ended) ::waitpid(m_pid, &status, 0);
    m_pid = -1;
    CommandResult r;
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = slurp(m_capture / "stdout");
    r.err = slurp(m_capture / "stderr");
    return r;
  }

 private:
  static std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  TempDir m_capture;
  pid_t m_pid = -1;
  mutable bool m_ended = false;
  mutable int m_status = 0;
};

inline CommandResult runChild(const std::vector<std::string>& args,
                              const ChildOptions& options = {}) {
  Child child(args, options);
  return child.finish();
}

// The unprivileged user the permission tests run as (permissions do not apply to root).
inline constexpr int kNobody = 65534;

// Lets another user read and enter `root` and everything below it (test folders are private).
inline void openToEveryone(const std::filesystem::path& root) {
  namespace fs = std::filesystem;
  fs::permissions(root, fs::perms(0755));
  for (const auto& e : fs::recursive_directory_iterator(root))
    fs::permissions(e.path(), e.is_directory() ? fs::perms(0755) : fs::perms(0644));
}

// A tmpfs of a given size mounted on a fresh folder (root only); unmounted by the destructor.
// A full tmpfs fails writes with ENOSPC, exactly like a full disk.
class TmpfsMount {
 public:
  explicit TmpfsMount(long long bytes) : m_dir("apparatus-tmpfs") {
    if (::geteuid() != 0) return;
    const std::string options = "size=" + std::to_string(bytes) + ",mode=0755";
    m_mounted = ::mount("tmpfs", m_dir.path().c_str(), "tmpfs", MS_NOSUID | MS_NODEV,
                        options.c_str()) == 0;
  }
  ~TmpfsMount() {
    if (m_mounted) ::umount2(m_dir.path().c_str(), MNT_DETACH);
  }
  TmpfsMount(const TmpfsMount&) = delete;
  TmpfsMount& operator=(const TmpfsMount&) = delete;

  bool mounted() const { return m_mounted; }
  const std::string& path() const { return m_dir.path(); }
  std::string operator/(const std::string& name) const { return m_dir / name; }
  // Gives the file system a new size (the files stay).
  bool resize(long long bytes) {
    const std::string options = "size=" + std::to_string(bytes);
    return ::mount("tmpfs", m_dir.path().c_str(), "tmpfs", MS_REMOUNT | MS_NOSUID | MS_NODEV,
                   options.c_str()) == 0;
  }

 private:
  TempDir m_dir;
  bool m_mounted = false;
};

}  // namespace apparatus::test
