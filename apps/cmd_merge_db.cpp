// apparatus merge-db OUT.sqlite A.sqlite B.sqlite ...: one study run on several machines,
// combined into one database (experiments/store_merge.hpp).
#include "apps/commands.hpp"
#include "experiments/store_merge.hpp"

#include <fmt/format.h>

#include <memory>

namespace apparatus::apps {

void addMergeDbCommand(CLI::App& app) {
  struct Options {
    std::string out;
    std::vector<std::string> inputs;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "merge-db",
      "Combine study databases of one protocol and stimulus set run on several machines");
  cmd->add_option("OUT", o->out, "Merged study database (a new file)")->required();
  cmd->add_option("DATABASE", o->inputs, "Study databases written by `apparatus run`")->required();
  cmd->footer(
      "Example:\n"
      "  apparatus merge-db study.sqlite room-a.sqlite room-b.sqlite room-c.sqlite\n"
      "Refuses databases whose sessions ran with different protocol texts or stimulus sets, and a\n"
      "participant code whose session differs between databases; the same session found twice\n"
      "is kept once. Counterbalancing rows restart at 0 on each machine (see docs/cluster.md).");
  cmd->callback([o] {
    std::vector<std::filesystem::path> inputs(o->inputs.begin(), o->inputs.end());
    const experiments::StoreMergeReport r = experiments::mergeStores(o->out, inputs);
    for (const auto& in : r.inputs)
      fmt::print(
          "  {}: {} session{}{}\n", in.file.string(), in.sessions, in.sessions == 1 ? "" : "s",
          in.duplicates ? fmt::format(" ({} already merged, kept once)", in.duplicates) : "");
    std::string names;
    for (const auto& p : r.protocols) names += (names.empty() ? "" : ", ") + p;
    fmt::print(
        "{}: {} sessions of {} participants ({}), {} responses, {} events; integrity {}; "
        "{:.2f} s\n",
        o->out, r.sessions, r.participants, names.empty() ? "no protocol" : names, r.responses,
        r.events, r.integrity, r.seconds);
    if (r.duplicateSessions > 0)
      fmt::print("note: {} session{} found in more than one database {} kept once\n",
                 r.duplicateSessions, r.duplicateSessions == 1 ? "" : "s",
                 r.duplicateSessions == 1 ? "was" : "were");
    if (r.sharedRows > 0)
      fmt::print(
          "note: {} counterbalancing row{} used by more than one participant (rows restart "
          "at 0 in each database)\n",
          r.sharedRows, r.sharedRows == 1 ? " is" : "s are");
  });
}

}  // namespace apparatus::apps
