// apparatus verify DIR: re-hash every file of a stimulus set against its manifest.
#include "apps/commands.hpp"
#include "stimuli/manifest.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <memory>

namespace apparatus::apps {

void addVerifyCommand(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "verify", "Re-hash a stimulus set's files and report any that differ from its manifest");
  cmd->add_option("DIR", *dir, "Stimulus-set folder (holding manifest.json)")->required();
  cmd->footer(
      "Example:\n  apparatus verify out/hazy\nExit status 1 when any file is missing, truncated or "
      "altered.");
  cmd->callback([dir] {
    std::filesystem::path folder = *dir;
    stimuli::Manifest manifest = stimuli::readManifest(folder / "manifest.json");
    auto problems = stimuli::verifyFiles(folder, manifest);
    std::size_t files = 0;
    for (const auto& s : manifest.stimuli) files += s.files.size();
    for (const auto& p : problems)
      fmt::print(stderr, "{}: {} ({})\n", (folder / p.path).string(), p.problem, p.stimulusId);
    if (!problems.empty()) {
      fmt::print(stderr, "apparatus: {} of {} files do not match {}\n", problems.size(), files,
                 (folder / "manifest.json").string());
      exitWith(1);
    }
    fmt::print("{}: {} stimuli, {} files, all match the manifest\n", folder.string(),
               manifest.stimuli.size(), files);
  });
}

}  // namespace apparatus::apps
