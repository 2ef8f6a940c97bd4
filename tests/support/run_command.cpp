#include "support/run_command.hpp"

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace apparatus::test {

static std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void execOrExit(const std::string& program, const std::vector<std::string>& args) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(program.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  ::execvp(program.c_str(), argv.data());
  _exit(127);
}

CommandResult runCommand(const std::string& program, const std::vector<std::string>& args) {
  TempDir dir("apparatus-run");
  std::string outPath = dir / "stdout", errPath = dir / "stderr";
  pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    FILE* out = std::fopen(outPath.c_str(), "wb");
    FILE* err = std::fopen(errPath.c_str(), "wb");
    if (!out || !err) _exit(127);
    ::dup2(fileno(out), STDOUT_FILENO);
    ::dup2(fileno(err), STDERR_FILENO);
    execOrExit(program, args);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error("waitpid failed");
  CommandResult result;
  result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = slurp(outPath);
  result.err = slurp(errPath);
  return result;
}

CommandResult runApparatus(const std::vector<std::string>& args) {
  return runCommand(APPARATUS_BINARY, args);
}

std::string whyNobodyCannotRun() {
  namespace fs = std::filesystem;
  if (::geteuid() != 0) return "not root: switching to user nobody needs root";
  for (const fs::path& start : {fs::path(APPARATUS_BINARY).parent_path(),
                                fs::path(APPARATUS_SOURCE_DIR)}) {
    for (fs::path p = fs::absolute(start); !p.empty(); p = p.parent_path()) {
      struct stat st {};
      if (::stat(p.c_str(), &st) == 0 && !(st.st_mode & S_IXOTH))
        return "user nobody cannot enter " + p.string() + " (closed to other users)";
      if (p == p.root_path()) break;
    }
  }
  return "";
}

TempDir::TempDir(const std::string& prefix) {
  std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
  if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
  m_path = pattern;
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(m_path, ignored);
}

}  // namespace apparatus::test
