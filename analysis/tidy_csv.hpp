// The tidy long table as CSV with a JSON sidecar describing every column, in the style of a
// BIDS "_beh.tsv"/".json" pair (and Psych-DS): the sidecar maps each column name to its
// Description, Units and Levels, so the CSV can be read in R or pandas without apparatus.
//
// One row per rating-scale response ("task" = "rating") or per 2AFC choice ("2afc"), in the
// order of the tables. Columns, in order:
//   participant_id, session_id, task, trial, block, repetition, practice, rt_ms,
//   stimulus_id, scale, rating                                     (rating rows; n/a otherwise)
//   stimulus_first, stimulus_second, choice, chosen_stimulus, correct, condition, level
//                                                                  (2afc rows; n/a otherwise)
//   then, for rating rows, the stimulus's space coordinates and parameters under their names
//   ("alpha_w", "material.k_n", ...), and for 2afc rows the same of both stimuli prefixed
//   "first." and "second.". Columns of a task that has no rows are left out.
// Missing values are "n/a". The sidecar's "apparatus:dataset" entry holds what the table alone
// cannot (protocol name and hash, the scales' poles, the 2AFC question and level variable, how
// many sessions were answered by simulated observers) and
// each column's "apparatus:role", so that readTidyCsv() rebuilds the same TidyData.
#pragma once

#include "analysis/tidy.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace apparatus::analysis {

struct TidyCsv {
  std::string csv;
  nlohmann::json sidecar;
};

TidyCsv tidyToCsv(const TidyData& data);
TidyData tidyFromCsv(const std::string& csv, const nlohmann::json& sidecar,
                     const std::string& file);

// The sidecar's path for a CSV: "data.csv" -> "data.json".
std::filesystem::path sidecarPath(const std::filesystem::path& csvFile);
// Writes FILE and its sidecar atomically.
void writeTidyCsv(const TidyData& data, const std::filesystem::path& csvFile);
// Reads FILE and its sidecar. Throws Error("csv.*") naming the file on bad input.
TidyData readTidyCsv(const std::filesystem::path& csvFile);

}  // namespace apparatus::analysis
