// Runs the real `apparatus` binary (or any command) for CLI tests and captures its output.
#pragma once

#include <string>
#include <vector>

namespace apparatus::test {

struct CommandResult {
  int exitCode = -1;
  std::string out;
  std::string err;
};

// In a forked child: replaces the process with `program args...` (searched in PATH when it has
// no slash); exits with 127 when that fails. Never returns.
[[noreturn]] void execOrExit(const std::string& program, const std::vector<std::string>& args);

// Runs `program args...` without a shell; stdout and stderr are captured separately.
CommandResult runCommand(const std::string& program, const std::vector<std::string>& args);
// Shorthand for the apparatus binary this suite was built with.
CommandResult runApparatus(const std::vector<std::string>& args);

// Why tests that switch to the unprivileged user `nobody` cannot run here, or "" when they can:
// they need root to switch, and `nobody` must reach the apparatus binary and the source tree
// (a checkout under a folder closed to other users, such as a mktemp -d folder, is not).
std::string whyNobodyCannotRun();

// A fresh empty folder under the system temporary folder, removed by the destructor.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "apparatus-test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return m_path; }
  std::string operator/(const std::string& name) const { return m_path + "/" + name; }

 private:
  std::string m_path;
};

}  // namespace apparatus::test
