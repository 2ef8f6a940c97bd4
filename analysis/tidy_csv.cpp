#include "analysis/tidy_csv.hpp"

#include "analysis/csv.hpp"
#include "core/error.hpp"
#include "core/file_io.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <set>

namespace apparatus::analysis {

using nlohmann::json;

namespace {

const std::vector<std::string> kRatingColumns{"stimulus_id", "scale", "rating"};
const std::vector<std::string> kChoiceColumns{
    "stimulus_first", "stimulus_second", "choice", "chosen_stimulus",
    "correct",        "condition",       "level"};
const std::vector<std::string> kCommonColumns{"participant_id", "session_id", "task",
                                              "trial",          "block",      "repetition",
                                              "practice",       "rt_ms",      "dropped_frames"};

// A stimulus parameter and the column that holds it.
struct ParamColumn {
  std::string name;     // as in StimulusInfo ("alpha_w", "material.k_n")
  std::string role;     // "space", "parameter", "text-parameter"
};

std::vector<ParamColumn> parameterColumns(const TidyData& data) {
  std::vector<ParamColumn> out;
  std::set<std::string> seen;
  for (const auto& name : data.spaceNames())
    if (seen.insert(name).second) out.push_back({name, "space"});
  std::set<std::string> numeric, text;
  for (const auto& s : data.stimuli) {
    for (const auto& [name, v] : s.space)
      if (seen.insert(name).second) out.push_back({name, "space"});
    for (const auto& [name, v] : s.numeric) numeric.insert(name);
    for (const auto& [name, v] : s.text) text.insert(name);
  }
  for (const auto& name : numeric)
    if (seen.insert(name).second) out.push_back({name, "parameter"});
  for (const auto& name : text)
    if (seen.insert(name).second) out.push_back({name, "text-parameter"});
  return out;
}

// Parameter names that would collide with a fixed column get a "stim." prefix.
std::string columnFor(const std::string& name, const std::set<std::string>& fixed) {
  return fixed.count(name) ? "stim." + name : name;
}

std::string valueOf(const StimulusInfo* s, const ParamColumn& p) {
  if (!s) return kMissing;
  if (p.role == "text-parameter") {
    auto it = s->text.find(p.name);
    return it == s->text.end() ? kMissing : it->second;
  }
  if (p.role == "space") {
    for (const auto& [name, value] : s->space)
      if (name == p.name) return csvNumber(value);
    return kMissing;
  }
  auto it = s->numeric.find(p.name);
  return it == s->numeric.end() ? kMissing : csvNumber(it->second);
}

std::string intField(int v) { return fmt::format("{}", v); }
std::string droppedField(int v) { return v < 0 ? std::string(kMissing) : intField(v); }

json describeParam(const ParamColumn& p, const std::string& which) {
  std::string what =
      p.role == "space" ? "Coordinate of the stimulus space" : "Resolved stimulus parameter";
  json col{
      {"Description", which.empty() ? fmt::format("{} '{}' of stimulus_id", what, p.name)
                                    : fmt::format("{} '{}' of stimulus_{}", what, p.name, which)},
      {"apparatus:role", p.role},
      {"apparatus:parameter", p.name}};
  if (!which.empty()) col["apparatus:member"] = which;
  return col;
}

}  // namespace

TidyCsv tidyToCsv(const TidyData& data) {
  const bool hasRatings = !data.ratings.empty(), hasChoices = !data.choices.empty();
  std::vector<std::string> header = kCommonColumns;
  if (hasRatings) header.insert(header.end(), kRatingColumns.begin(), kRatingColumns.end());
  if (hasChoices) header.insert(header.end(), kChoiceColumns.begin(), kChoiceColumns.end());
  std::set<std::string> fixed(kCommonColumns.begin(), kCommonColumns.end());
  fixed.insert(kRatingColumns.begin(), kRatingColumns.end());
  fixed.insert(kChoiceColumns.begin(), kChoiceColumns.end());
  std::vector<ParamColumn> params = parameterColumns(data);
  std::vector<std::string> ratingParamCols, firstCols, secondCols;
  for (const auto& p : params) {
    if (hasRatings) ratingParamCols.push_back(columnFor(p.name, fixed));
    if (hasChoices) {
      firstCols.push_back("first." + p.name);
      secondCols.push_back("second." + p.name);
    }
  }
  header.insert(header.end(), ratingParamCols.begin(), ratingParamCols.end());
  header.insert(header.end(), firstCols.begin(), firstCols.end());
  header.insert(header.end(), secondCols.begin(), secondCols.end());

  std::map<std::string, const StimulusInfo*> stimuli;
  for (const auto& s : data.stimuli) stimuli[s.id] = &s;
  auto find = [&](const std::string& id) -> const StimulusInfo* {
    auto it = stimuli.find(id);
    return it == stimuli.end() ? nullptr : it->second;
  };

  std::string csv = csvRow(header);
  std::vector<std::string> f;
  for (const auto& r : data.ratings) {
    f = {r.participant,          r.session,         "rating",
         intField(r.trial),      intField(r.block), intField(r.repetition),
         r.practice ? "1" : "0", csvNumber(r.rtMs), droppedField(r.droppedFrames),
         r.stimulusId,           r.scale,           csvNumber(r.rating)};
    if (hasChoices) f.insert(f.end(), kChoiceColumns.size(), kMissing);
    const StimulusInfo* s = find(r.stimulusId);
    for (const auto& p : params) f.push_back(valueOf(s, p));
    if (hasChoices) f.insert(f.end(), 2 * params.size(), kMissing);
    csv += csvRow(f);
  }
  for (const auto& c : data.choices) {
    f = {c.participant,          c.session,         "2afc",
         intField(c.trial),      intField(c.block), intField(c.repetition),
         c.practice ? "1" : "0", csvNumber(c.rtMs), droppedField(c.droppedFrames)};
    if (hasRatings) f.insert(f.end(), kRatingColumns.size(), kMissing);
    f.insert(f.end(), {c.stimulusFirst, c.stimulusSecond, intField(c.chosen), c.chosenStimulus(),
                       c.correct < 0 ? std::string(kMissing) : intField(c.correct),
                       c.condition.empty() ? kMissing : c.condition, csvNumber(c.level)});
    if (hasRatings) f.insert(f.end(), params.size(), kMissing);
    const StimulusInfo *a = find(c.stimulusFirst), *b = find(c.stimulusSecond);
    for (const auto& p : params) f.push_back(valueOf(a, p));
    for (const auto& p : params) f.push_back(valueOf(b, p));
    csv += csvRow(f);
  }

  json side = json::object();
  side["participant_id"] = {{"Description", "Pseudonymous participant code"}};
  side["session_id"] = {
      {"Description", "Session of the participant, as recorded in the study database"}};
  side["task"] = {{"Description", "Kind of trial"},
                  {"Levels",
                   {{"rating", "one response on one rating scale"},
                    {"2afc", "one two-alternative forced choice"}}}};
  side["trial"] = {{"Description",
                    "Index of the trial in the session's plan, 0-based, practice trials included"}};
  side["block"] = {{"Description", "Block of the trial, 0-based; -1 for practice trials"}};
  side["repetition"] = {
      {"Description", "Which showing of this stimulus (or pair) within the session, 1-based"}};
  side["practice"] = {
      {"Description", "Whether the trial was a practice trial (left out of the analysis)"},
      {"Levels", {{"0", "experimental trial"}, {"1", "practice trial"}}}};
  side["rt_ms"] = {{"Description",
                    "Response time from stimulus onset to the response (for a rating: to "
                    "the confirmation of the ratings)"},
                   {"Units", "ms"}};
  side["dropped_frames"] = {{"Description",
                             "Refreshes on which the trial's stimulus frame was not shown as "
                             "intended (n/a: not recorded, as for data exported before it was)"}};
  if (hasRatings) {
    json levels = json::object();
    for (const auto& s : data.scales)
      levels[s.name] = fmt::format("{} (0) to {} (1)", s.left, s.right);
    side["stimulus_id"] = {
        {"Description", "Stable id of the rated stimulus (as in the stimulus set's manifest)"}};
    side["scale"] = {{"Description", "Rating scale of this response"}, {"Levels", levels}};
    side["rating"] = {
        {"Description", "Slider position: 0 at the scale's left label, 1 at its right label"},
        {"Units", "arbitrary"}};
  }
  if (hasChoices) {
    side["stimulus_first"] = {
        {"Description", "Stimulus shown on the left (side by side) or first (sequential)"}};
    side["stimulus_second"] = {
        {"Description", "Stimulus shown on the right (side by side) or second (sequential)"}};
    side["choice"] = {
        {"Description", data.question.empty() ? "The participant's choice"
                                              : "The participant's answer to: " + data.question},
        {"Levels", {{"0", "first (left)"}, {"1", "second (right)"}}}};
    side["chosen_stimulus"] = {{"Description", "Id of the chosen stimulus"}};
    side["correct"] = {
        {"Description",
         "Whether the choice is the expected one (n/a when the protocol defines none)"},
        {"Levels", {{"0", "not the expected stimulus"}, {"1", "the expected stimulus"}}}};
    side["condition"] = {{"Description", "Condition the trial belongs to"}};
    side["level"] = {{"Description",
                      data.levelName.empty()
                          ? "Value of the condition variable"
                          : fmt::format("Value of '{}', the condition variable", data.levelName)}};
  }
  for (std::size_t i = 0; i < params.size(); ++i) {
    if (hasRatings) side[ratingParamCols[i]] = describeParam(params[i], "");
    if (hasChoices) {
      side[firstCols[i]] = describeParam(params[i], "first");
      side[secondCols[i]] = describeParam(params[i], "second");
    }
  }
  json scales = json::array();
  for (const auto& s : data.scales)
    scales.push_back({{"name", s.name}, {"left", s.left}, {"right", s.right}});
  json order = json::array();
  for (const auto& s : data.stimuli) order.push_back(s.id);
  side["apparatus:dataset"] = {{"format", "apparatus tidy table"},
                               {"version", 1},
                               {"protocol", data.protocolName},
                               {"protocol_hash", data.protocolHash},
                               {"source", data.source},
                               {"scales", scales},
                               {"question", data.question},
                               {"level_name", data.levelName},
                               {"stimulus_order", order},
                               {"sessions", data.sessions},
                               {"simulated_sessions", data.simulatedSessions},
                               {"observer_models", data.observerModels},
                               {"columns", header}};
  return {std::move(csv), std::move(side)};
}

TidyData tidyFromCsv(const std::string& text, const json& side, const std::string& file) {
  CsvTable table = parseCsv(text, file);
  TidyData data;
  auto fail = [&](const std::string& what) {
    throw core::Error("csv.not-tidy", what, core::FileLoc{file, 0, 0},
                      "the file and its .json sidecar must come from `apparatus export`");
  };
  if (!side.is_object() || !side.contains("apparatus:dataset"))
    fail("the sidecar has no apparatus:dataset entry");
  try {
    const json& d = side.at("apparatus:dataset");
    data.protocolName = d.value("protocol", "");
    data.protocolHash = d.value("protocol_hash", "");
    data.source = d.value("source", "");
    data.question = d.value("question", "");
    data.levelName = d.value("level_name", "");
    data.sessions = d.value("sessions", 0);
    data.simulatedSessions = d.value("simulated_sessions", 0);
    if (d.contains("observer_models"))
      data.observerModels = d.at("observer_models").get<std::vector<std::string>>();
    for (const auto& s : d.at("scales"))
      data.scales.push_back({s.at("name"), s.at("left"), s.at("right")});
    for (const auto& id : d.at("stimulus_order"))
      data.stimuli.push_back({id.get<std::string>(), {}, {}, {}});
  } catch (const json::exception& e) {
    fail(std::string("the sidecar's apparatus:dataset entry is malformed: ") + e.what());
  }
  auto col = [&](const std::string& name) {
    int c = table.column(name);
    if (c < 0) fail("missing column " + name);
    return std::size_t(c);
  };
  auto optionalCol = [&](const std::string& name) { return table.column(name); };
  std::size_t cParticipant = col("participant_id"), cSession = col("session_id"),
              cTask = col("task"), cTrial = col("trial"), cBlock = col("block"),
              cRep = col("repetition"), cPractice = col("practice"), cRt = col("rt_ms");
  const int cDropped = optionalCol("dropped_frames");  // absent from exports made before it was
  int cStim = optionalCol("stimulus_id"), cScale = optionalCol("scale"),
      cRating = optionalCol("rating");
  int cFirst = optionalCol("stimulus_first"), cSecond = optionalCol("stimulus_second"),
      cChoice = optionalCol("choice"), cCorrect = optionalCol("correct"),
      cCondition = optionalCol("condition"), cLevel = optionalCol("level");

  // Parameter columns, by the sidecar's roles; the space order is the column order.
  struct Param {
    std::size_t column;
    std::string name, role, member;
  };
  std::vector<Param> params;
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    auto it = side.find(table.header[c]);
    if (it == side.end() || !it->is_object() || !it->contains("apparatus:role")) continue;
    params.push_back({c, it->value("apparatus:parameter", table.header[c]),
                      it->value("apparatus:role", ""), it->value("apparatus:member", "")});
  }
  std::map<std::string, StimulusInfo> stimuli;
  auto record = [&](const std::vector<std::string>& row, const std::string& id,
                    const std::string& member, std::size_t r) {
    if (id.empty() || id == kMissing || stimuli.count(id)) return;
    StimulusInfo s;
    s.id = id;
    for (const auto& p : params) {
      if (p.member != member) continue;
      const std::string& v = row[p.column];
      if (v == kMissing) continue;
      if (p.role == "space")
        s.space.emplace_back(p.name, csvParseNumber(v, file, r, table.header[p.column]));
      else if (p.role == "parameter")
        s.numeric[p.name] = csvParseNumber(v, file, r, table.header[p.column]);
      else if (p.role == "text-parameter")
        s.text[p.name] = v;
    }
    stimuli[id] = std::move(s);
  };
  auto integer = [&](const std::string& v, std::size_t r, std::size_t c) {
    double x = csvParseNumber(v, file, r, table.header[c]);
    if (!std::isfinite(x) || x != std::floor(x))
      throw core::Error("csv.bad-number",
                        fmt::format("'{}' in column {} is not an integer", v, table.header[c]),
                        core::FileLoc{file, int(r) + 2, 0});
    return int(x);
  };
  auto droppedFrames = [&](const std::vector<std::string>& row, std::size_t r) {
    if (cDropped < 0 || row[std::size_t(cDropped)] == kMissing) return -1;
    return integer(row[std::size_t(cDropped)], r, std::size_t(cDropped));
  };
  // The columns every trial row has, rating or 2AFC.
  auto readTrial = [&](const std::vector<std::string>& row, std::size_t r, auto& x) {
    x.participant = row[cParticipant];
    x.session = row[cSession];
    x.trial = integer(row[cTrial], r, cTrial);
    x.block = integer(row[cBlock], r, cBlock);
    x.repetition = integer(row[cRep], r, cRep);
    x.practice = row[cPractice] == "1";
    x.rtMs = csvParseNumber(row[cRt], file, r, "rt_ms");
    x.droppedFrames = droppedFrames(row, r);
  };
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const auto& row = table.rows[r];
    const std::string& task = row[cTask];
    if (task == "rating") {
      if (cStim < 0 || cScale < 0 || cRating < 0)
        fail("rating rows need stimulus_id, scale and rating columns");
      RatingRow x;
      readTrial(row, r, x);
      x.stimulusId = row[std::size_t(cStim)];
      x.scale = row[std::size_t(cScale)];
      x.rating = csvParseNumber(row[std::size_t(cRating)], file, r, "rating");
      record(row, x.stimulusId, "", r);
      data.ratings.push_back(std::move(x));
    } else if (task == "2afc") {
      if (cFirst < 0 || cSecond < 0 || cChoice < 0)
        fail("2afc rows need stimulus_first, stimulus_second and choice");
      ChoiceRow x;
      readTrial(row, r, x);
      x.stimulusFirst = row[std::size_t(cFirst)];
      x.stimulusSecond = row[std::size_t(cSecond)];
      x.chosen = integer(row[std::size_t(cChoice)], r, std::size_t(cChoice));
      x.correct = cCorrect < 0 || row[std::size_t(cCorrect)] == kMissing
                      ? -1
                      : integer(row[std::size_t(cCorrect)], r, std::size_t(cCorrect));
      x.condition = cCondition < 0 || row[std::size_t(cCondition)] == kMissing
                        ? ""
                        : row[std::size_t(cCondition)];
      x.level = cLevel < 0 ? kNaN : csvParseNumber(row[std::size_t(cLevel)], file, r, "level");
      record(row, x.stimulusFirst, "first", r);
      record(row, x.stimulusSecond, "second", r);
      data.choices.push_back(std::move(x));
    } else {
      throw core::Error("csv.not-tidy", fmt::format("unknown task '{}'", task),
                        core::FileLoc{file, int(r) + 2, 0}, "task is 'rating' or '2afc'");
    }
  }
  // Stimuli in the recorded order; those without a row are dropped.
  std::vector<StimulusInfo> ordered;
  for (const auto& s : data.stimuli)
    if (auto it = stimuli.find(s.id); it != stimuli.end()) {
      ordered.push_back(std::move(it->second));
      stimuli.erase(it);
    }
  for (auto& [id, s] : stimuli) ordered.push_back(std::move(s));
  data.stimuli = std::move(ordered);
  return data;
}

std::filesystem::path sidecarPath(const std::filesystem::path& csvFile) {
  std::filesystem::path p = csvFile;
  p.replace_extension(".json");
  return p;
}

void writeTidyCsv(const TidyData& data, const std::filesystem::path& csvFile) {
  TidyCsv out = tidyToCsv(data);
  core::writeFileAtomic(csvFile, out.csv);
  core::writeFileAtomic(sidecarPath(csvFile), out.sidecar.dump(2) + "\n");
}

TidyData readTidyCsv(const std::filesystem::path& csvFile) {
  std::string csv = core::readFile(csvFile);
  std::filesystem::path sidecar = sidecarPath(csvFile);
  std::string text = core::readFile(sidecar);
  json side;
  try {
    side = json::parse(text);
  } catch (const json::parse_error& e) {
    throw core::Error("csv.bad-sidecar", e.what(), core::FileLoc{sidecar.string(), 0, 0},
                      "the sidecar must be the JSON file written by `apparatus export`");
  }
  return tidyFromCsv(csv, side, csvFile.string());
}

}  // namespace apparatus::analysis
