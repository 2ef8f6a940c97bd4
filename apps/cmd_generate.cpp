// apparatus generate PROTOCOL --out DIR: the protocol's whole stimulus set on disk.
#include "apps/commands.hpp"
#include "core/error.hpp"
#include "protocols/protocol.hpp"
#include "renderer/probe_table_cache.hpp"
#include "stimuli/generate.hpp"

#include <fmt/format.h>

#include <string>

#include <memory>

namespace apparatus::apps {

static stimuli::Shard parseShard(const std::string& text) {
  stimuli::Shard shard;
  auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t used = 0;
    shard.index = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("index");
    std::string count = text.substr(slash + 1);
    shard.count = std::stoi(count, &used);
    if (used != count.size()) throw std::invalid_argument("count");
  } catch (const std::exception&) {
    throw core::Error("cli.shard", fmt::format("--shard '{}' is not of the form I/N", text), {},
                      "for the second of four shards write --shard 2/4");
  }
  if (shard.count < 1 || shard.index < 1 || shard.index > shard.count)
    throw core::Error("cli.shard", fmt::format("--shard {}: I must be between 1 and N", text));
  return shard;
}

void addGenerateCommand(CLI::App& app) {
  struct Options {
    std::string protocol, out, shard;
    bool preview = false, allowOutside = false, noSheet = false;
    int jobs = 1, threads = 0;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "generate",
      "Render or manipulate every stimulus of a protocol, with a manifest and a contact sheet");
  cmd->add_option("PROTOCOL", o->protocol, "Protocol file (YAML)")->required();
  cmd->add_option("--out,-o", o->out, "Stimulus-set folder (created if needed)")->required();
  cmd->add_flag("--preview", o->preview,
                "Quarter size, a few frames, few samples: for fast iteration");
  cmd->add_option("--jobs,-j", o->jobs, "Stimuli made at the same time")->check(CLI::Range(1, 256));
  cmd->add_option("--threads", o->threads, "Render threads in all (default: all cores)")
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--shard", o->shard,
                  "Make only shard I of N (I/N, 1-based), for a cluster job array");
  cmd->add_flag("--no-contact-sheet", o->noSheet, "Do not write contact-sheet.png");
  cmd->add_flag("--allow-outside-paths", o->allowOutside,
                "Let the protocol name files outside its folder and assets/");
  cmd->footer(
      "Example:\n  apparatus generate protocols/hazy-gloss-rating.yaml --out out/hazy --preview\n"
      "Re-running skips every stimulus whose files match the manifest; `apparatus verify DIR`\n"
      "re-hashes a set.");
  cmd->callback([o] {
    protocols::LoadOptions load;
    load.allowOutsidePaths = o->allowOutside;
    protocols::Protocol protocol = protocols::load(o->protocol, load);
    stimuli::GenerateOptions options;
    options.outDir = o->out;
    options.preview = o->preview;
    options.jobs = o->jobs;
    options.threads = o->threads;
    options.contactSheet = !o->noSheet;
    if (!o->shard.empty()) options.shard = parseShard(o->shard);
    const auto cacheBefore = renderer::probe_table_cache::stats();
    stimuli::GenerateReport r = stimuli::generateSet(protocol, options);
    fmt::print("{}: {} stimuli{}: {} made ({} frames), {} already complete, in {:.1f} s\n",
               protocol.name, r.stimuli,
               options.shard.count > 1
                   ? fmt::format(" in shard {}/{}", options.shard.index, options.shard.count)
                   : "",
               r.made, r.frames, r.kept, r.seconds);
    fmt::print("exposure {:.6g}\n", r.exposure);
    if (const std::string tables = renderer::probe_table_cache::describeSince(cacheBefore);
        !tables.empty())
      fmt::print("probe tables: {}\n", tables);
    fmt::print("manifest: {}\n", r.manifest.string());
    if (!r.contactSheet.empty()) fmt::print("contact sheet: {}\n", r.contactSheet.string());
    if (!r.stale.empty())
      fmt::print(
          "note: {} stimuli of an earlier version of the protocol remain on disk but are no longer "
          "in the manifest (e.g. {})\n",
          r.stale.size(), r.stale.front());
  });
}

}  // namespace apparatus::apps
