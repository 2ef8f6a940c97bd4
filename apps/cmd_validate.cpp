// apparatus validate FILE...: check protocol files and report every problem with its location.
#include "apps/commands.hpp"
#include "protocols/diagnostics.hpp"
#include "protocols/protocol.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <memory>

namespace apparatus::apps {

void addValidateCommand(CLI::App& app) {
  struct Options {
    std::vector<std::string> files;
    bool allowOutside = false;
    bool quiet = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("validate", "Check protocol files; print every problem as FILE:LINE:COL");
  cmd->add_option("FILE", options->files, "Protocol files (.yaml)")->required();
  cmd->add_flag("--allow-outside-paths", options->allowOutside,
                "Let file references leave the protocol's folder and assets/");
  cmd->add_flag("-q,--quiet", options->quiet, "Print nothing for valid files");
  cmd->footer("Exit status: 0 when every file is valid, 1 otherwise (problems go to stderr).\n"
              "Example:\n  apparatus validate protocols/*.yaml");
  cmd->callback([options] {
    int failed = 0;
    for (const auto& file : options->files) {
      protocols::LoadOptions load;
      load.allowOutsidePaths = options->allowOutside;
      try {
        protocols::Protocol p = protocols::load(file, load);
        if (!options->quiet)
          fmt::print("{}: ok ({} stimuli, protocol hash {})\n", file, p.stimuli.space.size(),
                     p.hash.substr(0, 12));
      } catch (const protocols::ProtocolError& e) {
        ++failed;
        std::fflush(stdout);
        fmt::print(stderr, "{}", e.formatAll());
      }
    }
    std::fflush(stdout);
    if (failed > 0) {
      if (options->files.size() > 1)
        fmt::print(stderr, "{} of {} files have problems\n", failed, options->files.size());
      exitWith(1);
    }
  });
}

}  // namespace apparatus::apps
