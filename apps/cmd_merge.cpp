// apparatus merge OUT DIR...: join shard folders into one stimulus set.
#include "apps/commands.hpp"
#include "stimuli/generate.hpp"

#include <fmt/format.h>

#include <memory>

namespace apparatus::apps {

void addMergeCommand(CLI::App& app) {
  struct Options {
    std::string out;
    std::vector<std::string> shards;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("merge", "Join stimulus-set shards into one set, verifying every hash");
  cmd->add_option("OUT", o->out, "Merged stimulus-set folder")->required();
  cmd->add_option("DIR", o->shards, "Shard folders made by generate --shard")->required();
  cmd->footer(
      "Example:\n  apparatus merge out/hazy out/hazy-shard-1 out/hazy-shard-2 out/hazy-shard-3");
  cmd->callback([o] {
    std::vector<std::filesystem::path> dirs(o->shards.begin(), o->shards.end());
    auto r = stimuli::mergeSets(o->out, dirs);
    fmt::print("{}: {} stimuli from {} shards ({} files copied) in {:.2f} s\n", o->out, r.stimuli,
               dirs.size(), r.files, r.seconds);
  });
}

}  // namespace apparatus::apps
