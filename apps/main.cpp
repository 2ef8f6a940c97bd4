// apparatus: psychophysics of material and shape appearance, from one protocol file.
// Exit codes: 0 ok, 1 user error (bad input, failed check), 2 internal error (a bug).
#include "apps/commands.hpp"
#include "core/error.hpp"
#include "core/version.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  using namespace apparatus;
  CLI::App app{"apparatus: render, run and analyse perception experiments on materials and shapes "
               "from one declarative protocol file.",
               "apparatus"};
  app.set_version_flag("--version", std::string(core::softwareVersion()));
  app.require_subcommand(1);
  app.footer("Run `apparatus COMMAND --help` for a command's options and an example.");

  apps::addInfoCommand(app);
  apps::addValidateCommand(app);
  apps::addExpandCommand(app);
  apps::addRunCommand(app);
  apps::addSessionsCommand(app);
  apps::addMergeDbCommand(app);
  apps::addCalibrateCommand(app);
  apps::addRenderCommand(app);
  apps::addGenerateCommand(app);
  apps::addVerifyCommand(app);
  apps::addMergeCommand(app);
  apps::addPlanClusterCommand(app);
  apps::addWarpCommand(app);
  apps::addCorrelatesCommand(app);
  apps::addAnalyzeCommand(app);
  apps::addExportCommand(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : 1;
  } catch (const apps::ExitRequest& request) {
    return request.code;
  } catch (const core::Error& e) {
    std::fflush(stdout);
    fmt::print(stderr, "apparatus: {}\n", e.format());
    return 1;
  } catch (const core::InternalError& e) {
    std::fflush(stdout);
    fmt::print(stderr,
               "apparatus: {}\nThis is a bug in apparatus; please report it with the command "
               "you ran.\n",
               e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fflush(stdout);
    fmt::print(stderr, "apparatus: internal error: {}\n", e.what());
    return 2;
  }
  return 0;
}
