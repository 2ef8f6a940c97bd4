// The subcommands of `apparatus`. Each lives in its own cmd_*.cpp, parses its flags with
// CLI11 and calls one module function; main.cpp adds them in the order `--help` lists them.
#pragma once

#include <CLI/CLI.hpp>

namespace apparatus::apps {

// Ends the program with `code` (1 for a user-facing failure already reported) from inside a
// subcommand, after its output has been written.
struct ExitRequest {
  int code;
};
[[noreturn]] inline void exitWith(int code) { throw ExitRequest{code}; }

void addInfoCommand(CLI::App& app);
void addValidateCommand(CLI::App& app);
void addExpandCommand(CLI::App& app);
void addRunCommand(CLI::App& app);
void addSessionsCommand(CLI::App& app);
void addCalibrateCommand(CLI::App& app);
void addGenerateCommand(CLI::App& app);
void addVerifyCommand(CLI::App& app);
void addMergeCommand(CLI::App& app);
void addMergeDbCommand(CLI::App& app);
void addPlanClusterCommand(CLI::App& app);
void addRenderCommand(CLI::App& app);
void addWarpCommand(CLI::App& app);
void addCorrelatesCommand(CLI::App& app);
void addAnalyzeCommand(CLI::App& app);
void addExportCommand(CLI::App& app);

}  // namespace apparatus::apps
