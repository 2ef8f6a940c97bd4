// The experiment and display blocks (docs/protocols.md, "experiment", "display").
#include "protocols/loader.hpp"
#include "protocols/stimulus_spec.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <set>

namespace apparatus::protocols {

namespace {

const std::vector<std::string>& keyNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (char c = 'a'; c <= 'z'; ++c) n.emplace_back(1, c);
    for (char c = '0'; c <= '9'; ++c) n.emplace_back(1, c);
    for (const char* k : {"left", "right", "up", "down", "space", "enter", "tab", "backspace"})
      n.emplace_back(k);
    return n;
  }();
  return names;
}

void readScales(Reader& r, Block<ExperimentSpec>& b) {
  const YamlNode* scales = b.get("scales");
  ExperimentSpec& e = b.target();
  if (!scales) {
    b.missing("scales", "[{name: glossy, left: matte, right: glossy}]");
    return;
  }
  if (scales->isSequence() && scales->items.empty()) {
    r.error("protocol.missing-value", "experiment.scales has no scales", r.at(*scales),
            "add at least one scale, e.g. `- {name: glossy, left: matte, right: glossy}`");
    return;
  }
  if (!scales->isSequence()) {
    r.typeError(*scales, b.qualified("scales"), "a list of rating scales");
    return;
  }
  if (scales->items.size() > 32) {
    r.error("protocol.range", fmt::format("experiment.scales has {} scales; at most 32 are allowed",
                                          scales->items.size()),
            r.at(*scales), "split the study into several protocols");
    return;
  }
  std::map<std::string, core::FileLoc> seen;
  for (std::size_t i = 0; i < scales->items.size(); ++i) {
    ScaleSpec scale;
    Block<ScaleSpec> s(r, &scales->items[i], fmt::format("experiment.scales[{}]", i), "", scale, {},
                       r.at(*scales));
    if (!s.given()) continue;
    scale.loc = s.loc();
    s.text("name", &ScaleSpec::name, Need::Required, TextRule::Identifier);
    s.text("left", &ScaleSpec::left, Need::Required, TextRule::Line);
    s.text("right", &ScaleSpec::right, Need::Required, TextRule::Line);
    s.text("question", &ScaleSpec::question);
    s.finish();
    if (!scale.name.empty()) {
      core::FileLoc at = s.has("name") ? r.at(*scales->items[i].find("name")) : s.loc();
      auto [it, inserted] = seen.emplace(scale.name, at);
      if (!inserted) {
        r.error("protocol.duplicate-scale", fmt::format("duplicate scale name '{}'", scale.name),
                at,
                fmt::format("scale names must be unique; '{}' is first used at line {}", scale.name,
                            it->second.line));
        continue;
      }
    }
    e.scales.push_back(std::move(scale));
  }
}

// The coordinate of `value` among the levels of `var`, as StimulusSpec::space stores it.
std::optional<double> coordinateOf(const SpaceVariable& var, const YamlNode& value) {
  if (!value.isScalar()) return std::nullopt;
  if (var.isText) {
    auto it = std::find(var.labels.begin(), var.labels.end(), value.value);
    if (it == var.labels.end()) return std::nullopt;
    return double(it - var.labels.begin());
  }
  std::optional<double> n = parseNumber(value.value);
  if (!n) {
    auto e = Expression::parse(value.value, nullptr);
    if (!e || !e->isConstant()) return std::nullopt;
    n = e->evaluateConstant();
  }
  double v = normaliseNumber(*n);
  if (std::find(var.numbers.begin(), var.numbers.end(), v) == var.numbers.end())
    return std::nullopt;
  return v;
}

std::string levelsText(const SpaceVariable& var) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < var.size() && i < 12; ++i)
    out.push_back(var.isText ? var.labels[i] : formatNumber(var.numbers[i]));
  if (var.size() > 12) out.push_back("...");
  return fmt::format("{}", fmt::join(out, ", "));
}

// Every stimulus that is not itself a reference must find its reference in the space.
void checkReferences(Reader& r, const SpaceSpec& space, const PairingSpec& pairs,
                     const core::FileLoc& loc) {
  bool anyTest = false;
  for (const SpaceFactor& f : space.factors) {
    std::vector<long> refPos;  // reference value index per variable of the factor, -1 if none
    bool touches = false;
    for (const auto& name : f.variables) {
      auto it = pairs.reference.find(name);
      const SpaceVariable* var = space.find(name);
      long idx = -1;
      if (it != pairs.reference.end()) {
        touches = true;
        if (var->isText) idx = long(it->second);
        else
          idx = long(std::find(var->numbers.begin(), var->numbers.end(), it->second) -
                     var->numbers.begin());
      }
      refPos.push_back(idx);
    }
    if (!touches) continue;
    if (f.levelIndex.empty()) {
      // Plain variable or zip group: level L is value L of each variable.
      std::set<long> distinct(refPos.begin(), refPos.end());
      distinct.erase(-1);
      if (distinct.size() > 1 || (f.variables.size() > 1 && distinct.size() == 1 &&
                                  std::count(refPos.begin(), refPos.end(), -1) > 0)) {
        r.error("protocol.pairs",
                fmt::format("the reference sets zipped variables ({}) to values that never occur "
                            "together",
                            fmt::join(f.variables, ", ")),
                loc, "give the reference values of one zip level for every zipped variable");
        return;
      }
      if (f.levels > 1) anyTest = true;
      continue;
    }
    // Points: each point's partner has the reference values and the point's other values.
    for (std::size_t level = 0; level < f.levels; ++level) {
      const auto& idx = f.levelIndex[level];
      bool isRef = true;
      for (std::size_t v = 0; v < idx.size(); ++v)
        if (refPos[v] >= 0 && long(idx[v]) != refPos[v]) isRef = false;
      if (isRef) continue;
      anyTest = true;
      bool found = false;
      for (std::size_t other = 0; other < f.levels && !found; ++other) {
        const auto& o = f.levelIndex[other];
        bool match = true;
        for (std::size_t v = 0; v < o.size(); ++v) {
          std::size_t want = refPos[v] >= 0 ? std::size_t(refPos[v]) : idx[v];
          if (o[v] != want) match = false;
        }
        found = match;
      }
      if (!found) {
        std::vector<std::string> desc;
        for (std::size_t v = 0; v < idx.size(); ++v) {
          const SpaceVariable* var = space.find(f.variables[v]);
          desc.push_back(
              fmt::format("{} = {}", var->name,
                          var->isText ? var->labels[idx[v]] : formatNumber(var->numbers[idx[v]])));
        }
        r.error("protocol.pairs",
                fmt::format("the point {} has no reference point in stimuli.space.points",
                            fmt::join(desc, ", ")),
                loc, "add the matching reference point (the same values, with the reference's "
                     "values for the reference variables)");
        return;
      }
    }
  }
  if (!anyTest) {
    r.error("protocol.pairs", "every stimulus is a reference, so no pairs can be formed", loc,
            "the space needs stimuli that differ from the reference in the reference variables");
  }
}

void readPairs(Reader& r, Block<ExperimentSpec>& b, const SpaceSpec& space) {
  ExperimentSpec& e = b.target();
  Block<PairingSpec> p = b.child("pairs", &ExperimentSpec::pairs);
  auto kind = p.discriminator<PairingKind>("kind", Need::Optional, PairingKind::Reference);
  if (!kind) return;
  e.pairs.kind = *kind;
  p.choice("sides", &PairingSpec::sides);
  if (*kind == PairingKind::AllPairs) {
    p.unused({"reference"}, "with kind: all-pairs", "remove it, or use kind: reference");
    std::uint64_t n = space.size();
    if (n < 2)
      r.error("protocol.pairs", "all-pairs needs at least two stimuli", p.loc(),
              "add values to stimuli.space");
    else if (n <= kMaxStimuli && n * (n - 1) / 2 > kMaxStimuli)
      r.error("protocol.pairs",
              fmt::format("all-pairs of {} stimuli gives {} pairs; at most {} are allowed", n,
                          n * (n - 1) / 2, kMaxStimuli),
              p.loc(), "use kind: reference, or fewer stimuli");
    p.finish();
    return;
  }
  const YamlNode* ref = p.get("reference");
  if (!ref) {
    if (p.given()) p.missing("reference", "{alpha: 0}");
    else b.missing("pairs", "{kind: reference, reference: {alpha: 0}}");
    p.finish();
    return;
  }
  if (!ref->isMap() || ref->keys.empty()) {
    r.typeError(*ref, p.qualified("reference"),
                "a map of space variables and their reference values");
    p.finish();
    return;
  }
  bool ok = true;
  std::vector<std::string> names;
  for (const auto& v : space.variables) names.push_back(v.name);
  for (std::size_t k = 0; k < ref->keys.size(); ++k) {
    const auto& key = ref->keys[k];
    const SpaceVariable* var = space.find(key.text);
    if (!var) {
      std::string hint = suggestion(key.text, names);
      r.error("protocol.unknown-variable",
              fmt::format("the reference names '{}', which is not a space variable",
                          printableText(key.text)),
              r.at(key.line, key.column), hint.empty() ? "name a variable of stimuli.space" : hint);
      ok = false;
      continue;
    }
    auto coord = coordinateOf(*var, ref->items[k]);
    if (!coord) {
      r.error("protocol.pairs",
              fmt::format("the reference value {} is not a value of {}", ref->items[k].describe(),
                          var->name),
              r.at(ref->items[k]),
              fmt::format("{} takes the values: {}", var->name, levelsText(*var)));
      ok = false;
      continue;
    }
    e.pairs.reference[key.text] = *coord;
  }
  if (ok) checkReferences(r, space, e.pairs, r.at(*ref));
  p.finish();
}

void readCorrect(Reader& r, Block<ExperimentSpec>& b, const SpaceSpec& space) {
  ExperimentSpec& e = b.target();
  Block<CorrectSpec> c = b.child("correct", &ExperimentSpec::correct);
  if (!c.given()) return;
  c.choice("choose", &CorrectSpec::choose, Need::Required);
  c.text("variable", &CorrectSpec::variable, Need::Required, TextRule::Identifier);
  c.finish();
  if (e.correct.variable.empty()) return;
  const SpaceVariable* var = space.find(e.correct.variable);
  core::FileLoc at = c.keyLoc("variable");
  if (!var) {
    std::vector<std::string> names;
    for (const auto& v : space.variables) names.push_back(v.name);
    std::string hint = suggestion(e.correct.variable, names);
    r.error("protocol.unknown-variable",
            fmt::format("experiment.correct names '{}', which is not a space variable",
                        e.correct.variable),
            at, hint.empty() ? "name a numeric variable of stimuli.space" : hint);
  } else if (var->isText) {
    r.error("protocol.correct",
            fmt::format("experiment.correct needs a numeric variable; '{}' is text", var->name), at,
            "name a variable whose values are numbers");
  } else if (e.pairs.kind == PairingKind::Reference && !e.pairs.reference.empty() &&
             !e.pairs.reference.count(var->name)) {
    r.error(
        "protocol.correct",
        fmt::format("'{}' is not a reference variable, so both members of a pair share its value",
                    var->name),
        at,
        fmt::format("name one of the reference variables: {}", fmt::join(
                                                                   [&] {
                                                                     std::vector<std::string> n;
                                                                     for (const auto& [k, v] :
                                                                          e.pairs.reference)
                                                                       n.push_back(k);
                                                                     return n;
                                                                   }(),
                                                                   ", ")));
  }
}

void readKeys(Reader& r, Block<ExperimentSpec>& b) {
  ExperimentSpec& e = b.target();
  Block<KeysSpec> k = b.child("keys", &ExperimentSpec::keys);
  std::map<std::string, std::string> seen;  // key name -> setting
  for (auto [name, member] :
       {std::pair{"left", &KeysSpec::left}, std::pair{"right", &KeysSpec::right},
        std::pair{"next", &KeysSpec::next}}) {
    const YamlNode* v = k.has(name) ? k.get(name) : nullptr;
    k.text(name, member, Need::Optional, TextRule::Line);
    std::string& key = e.keys.*member;
    core::FileLoc at = v ? r.at(*v) : k.loc();
    if (v && key != v->value) continue;  // already reported
    if (key == "escape") {
      r.error("protocol.key", fmt::format("experiment.keys.{} = escape is reserved", name), at,
              "escape pauses the session and asks whether to abort; choose another key");
      continue;
    }
    const auto& names = keyNames();
    if (std::find(names.begin(), names.end(), key) == names.end()) {
      std::string hint = closestMatch(key, names);
      r.error("protocol.key",
              fmt::format("experiment.keys.{} = '{}' is not a key name", name, printableText(key)),
              at,
              hint.empty() ? "use a-z, 0-9, left, right, up, down, space, enter, tab or backspace"
                           : fmt::format("did you mean '{}'?", hint));
      continue;
    }
    auto [it, inserted] = seen.emplace(key, name);
    if (!inserted) {
      r.error("protocol.key",
              fmt::format("experiment.keys.{} and experiment.keys.{} are both '{}'", it->second,
                          name, key),
              at, "each response needs its own key");
    }
  }
  k.finish();
}

}  // namespace

void readExperiment(Reader& r, const YamlNode* node, const core::FileLoc& where,
                    ExperimentSpec& e, const SpaceSpec& space) {
  Block<ExperimentSpec> b(r, node, "experiment", "", e, {}, where);
  if (!b.given()) return;
  e.loc = b.loc();
  auto task = b.discriminator<TaskKind>("task", Need::Required, std::nullopt);
  if (task) e.task = *task;
  if (task == TaskKind::Rating) {
    readScales(r, b);
    b.unused({"question", "pairs", "correct", "presentation", "feedback"}, "in a rating task",
             "remove it, or use task: 2afc");
  } else if (task == TaskKind::TwoAfc) {
    b.text("question", &ExperimentSpec::question, Need::Required);
    if (b.has("question") && e.question.find_first_not_of(" \t\n") == std::string::npos)
      r.error("protocol.missing-value", "experiment.question is empty", b.keyLoc("question"),
              "write the question participants answer, e.g. \"Which object looks glossier?\"");
    readPairs(r, b, space);
    readCorrect(r, b, space);
    b.choice("presentation", &ExperimentSpec::presentation);
    b.boolean("feedback", &ExperimentSpec::feedback);
    b.unused({"scales"}, "in a 2afc task (it asks one question)", "remove it, or use task: rating");
    if (e.feedback && e.correct.choose == CorrectChoice::None)
      r.error("protocol.feedback", "experiment.feedback needs to know the correct answer",
              b.keyLoc("feedback"), "add `correct: {choose: lower, variable: alpha}` (or higher)");
  }
  b.integer("repetitions", &ExperimentSpec::repetitions, 1, 1000);
  b.choice("order", &ExperimentSpec::order);
  b.boolean("loop_animation", &ExperimentSpec::loopAnimation);

  Block<BlockSpec> blocks = b.child("blocks", &ExperimentSpec::blocks);
  auto blockKind = blocks.discriminator<BlockKind>("kind", Need::Optional, BlockKind::None);
  if (blockKind) {
    e.blocks.kind = *blockKind;
    blocks.choice("order", &BlockSpec::order);
    if (*blockKind == BlockKind::Variable) {
      blocks.text("variable", &BlockSpec::variable, Need::Required, TextRule::Identifier);
      if (!e.blocks.variable.empty() && !space.find(e.blocks.variable)) {
        std::vector<std::string> names;
        for (const auto& v : space.variables) names.push_back(v.name);
        std::string hint = suggestion(e.blocks.variable, names);
        r.error("protocol.unknown-variable",
                fmt::format("experiment.blocks.variable names '{}', which is not a space variable",
                            e.blocks.variable),
                blocks.keyLoc("variable"),
                hint.empty() ? "name a variable of stimuli.space" : hint);
      }
    } else {
      blocks.unused({"variable"}, fmt::format("with blocks of kind {}", toString(*blockKind)),
                    "remove it, or use kind: variable");
    }
    if (*blockKind == BlockKind::Count)
      blocks.integer("count", &BlockSpec::count, 1, 1000, Need::Required);
    else blocks.unused({"count"}, fmt::format("with blocks of kind {}", toString(*blockKind)),
                       "remove it, or use kind: count");
  }
  blocks.finish();

  Block<PracticeSpec> practice = b.child("practice", &ExperimentSpec::practice);
  practice.integer("trials", &PracticeSpec::trials, 0, 1000);
  practice.choice("selection", &PracticeSpec::selection);
  practice.boolean("feedback", &PracticeSpec::feedback);
  if (e.practice.feedback &&
      (e.task == TaskKind::Rating || e.correct.choose == CorrectChoice::None))
    r.error(
        "protocol.feedback",
        e.task == TaskKind::Rating ? "experiment.practice.feedback has no effect in a rating task"
                                   : "experiment.practice.feedback needs experiment.correct",
        practice.keyLoc("feedback"),
        e.task == TaskKind::Rating ? "remove it; ratings have no correct answer"
                                   : "add `correct: {choose: lower, variable: alpha}` (or higher)");
  practice.finish();

  Block<BreakSpec> breaks = b.child("breaks", &ExperimentSpec::breaks);
  breaks.integer("every", &BreakSpec::every, 0, 100000);
  breaks.number("min_seconds", &BreakSpec::minSeconds, Range::closed(0, 3600));
  breaks.finish();

  Block<DurationsSpec> d = b.child("durations", &ExperimentSpec::durations);
  d.number("fixation_ms", &DurationsSpec::fixationMs, Range::closed(0, 60000));
  d.number("presentation_ms", &DurationsSpec::presentationMs, Range::closed(0, 600000));
  d.number("isi_ms", &DurationsSpec::isiMs, Range::closed(0, 60000));
  d.number("response_window_ms", &DurationsSpec::responseWindowMs, Range::closed(0, 600000));
  d.number("iti_ms", &DurationsSpec::itiMs, Range::closed(0, 60000));
  d.finish();

  readKeys(r, b);

  Block<TextsSpec> t = b.child("texts", &ExperimentSpec::texts);
  t.text("instructions", &TextsSpec::instructions);
  t.text("practice", &TextsSpec::practice);
  t.text("break", &TextsSpec::breakText);
  t.text("end", &TextsSpec::end);
  t.finish();
  b.finish();
}

void readDisplay(Reader& r, const YamlNode* node, const core::FileLoc& where,
                 DisplaySpec& display) {
  Block<DisplaySpec> b(r, node, "display", "", display, {}, where);
  b.number("viewing_distance_cm", &DisplaySpec::viewingDistanceCm, Range::leftOpen(0, 1000));
  b.number("stimulus_deg", &DisplaySpec::stimulusDeg, Range::leftOpen(0, 120));
  b.number("background", &DisplaySpec::background, Range::closed(0, 1));
  b.file("profile", &DisplaySpec::profile);
  b.integer("monitor", &DisplaySpec::monitor, 0, 16);
  b.boolean("fullscreen", &DisplaySpec::fullscreen);
  b.finish();
}

}  // namespace apparatus::protocols
