// apparatus expand FILE: list every stimulus of a protocol with its id and resolved parameters.
#include "apps/commands.hpp"
#include "protocols/expression.hpp"
#include "protocols/protocol.hpp"
#include "protocols/stimulus_spec.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <map>
#include <memory>

namespace apparatus::apps {

namespace {

// Leaves of a JSON object as "a.b.c" -> value text (lists by index: "layers.0.seed").
void flatten(const nlohmann::json& j, const std::string& prefix,
             std::map<std::string, std::string>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) flatten(j[i], fmt::format("{}.{}", prefix, i), out);
  } else if (j.is_string()) {
    out[prefix] = j.get<std::string>();
  } else if (j.is_number_float()) {
    out[prefix] = protocols::formatNumber(j.get<double>());
  } else {
    out[prefix] = j.dump();
  }
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

void addExpandCommand(CLI::App& app) {
  struct Options {
    std::string file;
    std::string format = "csv";
    bool allowOutside = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("expand", "List every stimulus of a protocol: id, then its parameters");
  cmd->add_option("FILE", options->file, "Protocol file (.yaml)")->required();
  cmd->add_option("--format", options->format, "csv (one row per stimulus) or json")
      ->check(CLI::IsMember({"csv", "json"}));
  cmd->add_flag("--allow-outside-paths", options->allowOutside,
                "Let file references leave the protocol's folder and assets/");
  cmd->footer(
      "CSV columns: stimulus_id, the space variables, the defined values, seed, then every\n"
      "resolved parameter as a dotted name (material.k_n, render.size.0, ...).\n"
      "Example:\n  apparatus expand protocols/hazy-gloss-rating.yaml --format csv");
  cmd->callback([options] {
    protocols::LoadOptions load;
    load.allowOutsidePaths = options->allowOutside;
    protocols::Protocol p = protocols::load(options->file, load);
    if (options->format == "json") {
      nlohmann::ordered_json all = nlohmann::ordered_json::array();
      protocols::expandEach(p, [&](const protocols::StimulusSpec& s) {
        nlohmann::ordered_json row;
        row["stimulus_id"] = s.id;
        row["index"] = s.index;
        row["seed"] = s.seed;
        row["space"] = s.space;
        row["labels"] = s.labels;
        row["derived"] = s.derived;
        row["stimulus"] = s.params["stimulus"];
        all.push_back(std::move(row));
      });
      nlohmann::ordered_json doc;
      doc["protocol"] = p.name;
      doc["protocol_hash"] = p.hash;
      doc["stimuli"] = std::move(all);
      fmt::print("{}\n", doc.dump(2));
      return;
    }
    bool header = true;
    std::vector<std::string> paramColumns;
    protocols::expandEach(p, [&](const protocols::StimulusSpec& s) {
      std::map<std::string, std::string> params;
      flatten(s.params["stimulus"], "", params);
      if (header) {
        std::vector<std::string> cols{"stimulus_id"};
        for (const auto& v : p.stimuli.space.variables) cols.push_back(v.name);
        for (const auto& d : p.stimuli.definitions) cols.push_back(d.name);
        cols.push_back("seed");
        for (const auto& [k, v] : params) {
          cols.push_back(k);
          paramColumns.push_back(k);
        }
        for (auto& c : cols) c = csvField(c);
        fmt::print("{}\n", fmt::join(cols, ","));
        header = false;
      }
      std::vector<std::string> row{csvField(s.id)};
      for (const auto& v : p.stimuli.space.variables) {
        auto label = s.labels.find(v.name);
        row.push_back(csvField(
            label != s.labels.end() ? label->second : protocols::formatNumber(s.space.at(v.name))));
      }
      for (const auto& d : p.stimuli.definitions)
        row.push_back(protocols::formatNumber(s.derived.at(d.name)));
      row.push_back(fmt::format("{}", s.seed));
      for (const auto& k : paramColumns) {
        auto it = params.find(k);
        row.push_back(csvField(it == params.end() ? "" : it->second));
      }
      fmt::print("{}\n", fmt::join(row, ","));
    });
  });
}

}  // namespace apparatus::apps
