// apparatus export DB --format csv -o FILE: the tidy long table of a study for R or pandas.
#include "analysis/load.hpp"
#include "analysis/tidy_csv.hpp"
#include "apps/commands.hpp"
#include "core/error.hpp"

#include <fmt/format.h>

#include <memory>

namespace apparatus::apps {

void addExportCommand(CLI::App& app) {
  struct Options {
    std::string database;
    std::string format = "csv";
    std::string output;
    std::string protocol;
    std::string manifest;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("export",
                                     "Write a study's responses as one tidy CSV table with a JSON "
                                     "sidecar describing every column");
  cmd->add_option("DATABASE", o->database, "Study database written by `apparatus run`")->required();
  cmd->add_option("--format", o->format, "Output format (csv)")->capture_default_str();
  cmd->add_option("-o,--output", o->output,
                  "The CSV file; the sidecar is written beside it with .json")
      ->required();
  cmd->add_option("--protocol", o->protocol, "Only the sessions of this protocol (default: all)");
  cmd->add_option(
      "--manifest", o->manifest,
      "Stimulus parameters from this manifest.json instead of expanding the stored protocol");
  cmd->footer(
      "Example:\n  apparatus export out/demo/study.sqlite --format csv -o out/demo/study.csv\n"
      "  (R: read.csv(\"study.csv\", na.strings = \"n/a\"); pandas: pd.read_csv(\"study.csv\"))");
  cmd->callback([o] {
    if (o->format != "csv")
      throw core::Error("export.bad-format", "unknown --format '" + o->format + "'", {},
                        "csv is the one format (with a BIDS-style .json sidecar)");
    analysis::StoreLoadOptions lo;
    lo.protocol = o->protocol;
    lo.manifest = o->manifest;
    analysis::TidyData data = analysis::loadStore(o->database, lo);
    analysis::writeTidyCsv(data, o->output);
    fmt::print("wrote {} ({} rating rows, {} choice rows) and {}\n", o->output, data.ratings.size(),
               data.choices.size(), analysis::sidecarPath(o->output).string());
  });
}

}  // namespace apparatus::apps
