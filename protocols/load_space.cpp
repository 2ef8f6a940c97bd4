// stimuli.space (variables, ranges, zip groups, explicit points) and stimuli.define.
#include "protocols/loader.hpp"
#include "protocols/stimulus_spec.hpp"

#include <cmath>
#include <set>

namespace apparatus::protocols {

namespace {

constexpr std::size_t kMaxLabel = 200;

bool reservedName(const std::string& name) { return name == "zip" || name == "points"; }

// One value of a space list: a number (plain scalars that read as a number or a constant
// expression) or text (everything else, and every quoted scalar).
struct Level {
  bool isText = false;
  double number = 0;
  std::string text;
};

std::optional<Level> readLevel(Reader& r, const YamlNode& node, const std::string& what) {
  if (node.isNull()) {
    r.error("protocol.missing-value", fmt::format("{} has an empty value", what), r.at(node),
            "write a number or a text value, or remove the empty entry");
    return std::nullopt;
  }
  if (!node.isScalar()) {
    r.typeError(node, what, "a number or a text value");
    return std::nullopt;
  }
  if (node.plain) {
    if (auto n = parseNumber(node.value)) return Level{false, *n, {}};
    if (auto e = Expression::parse(node.value, nullptr); e && e->isConstant()) {
      double v = e->evaluateConstant();
      if (!std::isfinite(v)) {
        r.error("protocol.expression",
                fmt::format("{} = {} does not give a finite number", what, e->canonical()),
                r.at(node), "check for a division by zero");
        return std::nullopt;
      }
      return Level{false, v, {}};
    }
  }
  const std::string& t = node.value;
  if (t.empty() || t.size() > kMaxLabel || t.find('\n') != std::string::npos ||
      t.find("${") != std::string::npos) {
    r.error(
        "protocol.space-value",
        fmt::format("{} = '{}' is not a usable text value", what, printableText(t)), r.at(node),
        fmt::format("text values are one line of 1 to {} characters without ${{...}}", kMaxLabel));
    return std::nullopt;
  }
  return Level{true, 0, t};
}

std::string levelText(const Level& l) {
  return l.isText ? "'" + l.text + "'" : formatNumber(l.number);
}

// Fills `var` from a list of levels; reports mixed kinds and repeated values.
bool setLevels(Reader& r, SpaceVariable& var, const std::vector<Level>& levels,
               const std::vector<const YamlNode*>& nodes, const std::string& what) {
  bool ok = true;
  var.isText = !levels.empty() && levels[0].isText;
  for (std::size_t i = 1; i < levels.size(); ++i) {
    if (levels[i].isText != var.isText) {
      r.error("protocol.space-mixed",
              fmt::format("{} mixes numbers and text ({} and {})", what, levelText(levels[0]),
                          levelText(levels[i])),
              r.at(*nodes[i]),
              "make every value a number, or quote them all to make them text");
      return false;
    }
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    double n = normaliseNumber(levels[i].number);
    std::string key = var.isText ? levels[i].text : formatNumber(n);
    if (!seen.insert(key).second) {
      r.error("protocol.space-duplicate",
              fmt::format("{} lists the value {} twice", what, levelText(levels[i])),
              r.at(*nodes[i]),
              "each value of a space variable must be different; remove the repeat");
      ok = false;
      continue;
    }
    if (var.isText) var.labels.push_back(levels[i].text);
    else var.numbers.push_back(n);
  }
  return ok;
}

struct RangeSpec {
  double from = 0, to = 0;
  int steps = 0;
  RangeSpacing spacing = RangeSpacing::Linear;
};

bool readRange(Reader& r, const YamlNode& node, SpaceVariable& var, const std::string& what) {
  RangeSpec spec;
  Block<RangeSpec> b(r, &node, what, "", spec, {}, r.at(node));
  std::size_t before = r.diag().count();
  b.number("from", &RangeSpec::from, Range::any(), Need::Required);
  b.number("to", &RangeSpec::to, Range::any(), Need::Required);
  b.integer("steps", &RangeSpec::steps, 1, int(kMaxStimuli), Need::Required);
  b.choice("spacing", &RangeSpec::spacing);
  b.finish();
  if (r.diag().count() != before) return false;
  if (spec.steps == 1 && spec.from != spec.to) {
    r.error("protocol.range", fmt::format("{} has steps: 1 but from != to", what), r.at(node),
            "use steps: 2 or more to go from `from` to `to`, or list the single value as [x]");
    return false;
  }
  if (spec.steps > 1 && spec.from == spec.to) {
    r.error("protocol.space-duplicate",
            fmt::format("{} repeats one value {} times (from = to)", what, spec.steps), r.at(node),
            "make from and to different, or use steps: 1");
    return false;
  }
  if (spec.spacing == RangeSpacing::Log && (spec.from <= 0 || spec.to <= 0)) {
    r.error("protocol.range", fmt::format("{} is log-spaced, so from and to must be > 0", what),
            r.at(node), "use positive bounds, or spacing: linear");
    return false;
  }
  var.isText = false;
  var.numbers.reserve(std::size_t(spec.steps));
  for (int i = 0; i < spec.steps; ++i) {
    double t = spec.steps == 1 ? 0.0 : double(i) / double(spec.steps - 1);
    double v;
    if (i == 0) {
      v = spec.from;
    } else if (i == spec.steps - 1) {
      v = spec.to;
    } else if (spec.spacing == RangeSpacing::Linear) {
      v = spec.from + (spec.to - spec.from) * t;  // IEEE arithmetic: the same bits everywhere
    } else {
      v = std::exp(std::log(spec.from) + (std::log(spec.to) - std::log(spec.from)) * t);
      // exp and log may differ in the last bit between maths libraries; 12 significant
      // digits make log ranges give the same values (and ids) on every machine.
      v = std::strtod(fmt::format("{:.12g}", v).c_str(), nullptr);
    }
    var.numbers.push_back(normaliseNumber(v));
  }
  for (std::size_t i = 1; i < var.numbers.size(); ++i) {
    if (var.numbers[i] == var.numbers[i - 1]) {
      r.error("protocol.space-duplicate",
              fmt::format("{} has steps too fine to tell apart ({} twice)", what,
                          formatNumber(var.numbers[i])),
              r.at(node), "use fewer steps");
      return false;
    }
  }
  return true;
}

bool readVariable(Reader& r, const YamlNode::Key& key, const YamlNode& node, SpaceVariable& var) {
  std::string what = "stimuli.space." + key.text;
  var.name = key.text;
  var.loc = r.at(key.line, key.column);
  if (node.isSequence()) {
    if (node.items.empty()) {
      r.error("protocol.space-empty", fmt::format("{} has no values", what), r.at(node),
              "list at least one value, e.g. [0.1, 0.2]");
      return false;
    }
    std::vector<Level> levels;
    std::vector<const YamlNode*> nodes;
    bool ok = true;
    for (std::size_t i = 0; i < node.items.size(); ++i) {
      auto level = readLevel(r, node.items[i], fmt::format("{}[{}]", what, i));
      if (!level) {
        ok = false;
        continue;
      }
      levels.push_back(*level);
      nodes.push_back(&node.items[i]);
    }
    return ok && setLevels(r, var, levels, nodes, what);
  }
  if (node.isMap()) return readRange(r, node, var, what);
  r.error(
      "protocol.type",
      fmt::format("{} must be a list of values or a range {{from, to, steps}}, got {}", what,
                  node.describe()),
      r.at(node),
      fmt::format("write `{}: [0.1, 0.2]` or `{}: {{from: 0.1, to: 0.2, steps: 2}}`; a fixed value "
                  "belongs in stimuli.define",
                  key.text, key.text));
  return false;
}

}  // namespace

void readSpace(Reader& r, const YamlNode* node, const core::FileLoc& where, SpaceSpec& space) {
  if (!node || node->isNull()) return;  // one stimulus
  if (!node->isMap()) {
    r.typeError(*node, "stimuli.space", "a map of variables (name: values)");
    return;
  }
  const YamlNode* zip = nullptr;
  const YamlNode* points = nullptr;
  std::size_t pointsPosition = 0;
  std::set<std::string> declared;
  // Variables in file order; `points` variables go where the points key is.
  std::vector<std::size_t> position;  // key index of each variable
  bool ok = true;

  for (std::size_t k = 0; k < node->keys.size(); ++k) {
    const YamlNode::Key& key = node->keys[k];
    if (key.text == "zip") {
      zip = &node->items[k];
      continue;
    }
    if (key.text == "points") {
      points = &node->items[k];
      pointsPosition = k;
      continue;
    }
    if (!isIdentifier(key.text)) {
      r.error("protocol.name",
              fmt::format("'{}' is not a valid variable name", printableText(key.text)),
              r.at(key.line, key.column),
              "use letters, digits and '_', starting with a letter, e.g. `alpha_w`");
      ok = false;
      continue;
    }
    SpaceVariable var;
    if (!readVariable(r, key, node->items[k], var)) {
      ok = false;
      // Keep the name (with a stand-in value) so that expressions using it are not reported
      // as naming an unknown variable as well.
      var = SpaceVariable{};
      var.name = key.text;
      var.loc = r.at(key.line, key.column);
      var.numbers = {0};
    }
    declared.insert(var.name);
    space.variables.push_back(std::move(var));
    position.push_back(k);
  }

  // points: one factor whose levels are the listed tuples.
  SpaceFactor pointsFactor;
  std::vector<SpaceVariable> pointVars;
  if (points) {
    std::string what = "stimuli.space.points";
    if (!points->isSequence() || points->items.empty()) {
      r.typeError(*points, what, "a list of points such as {alpha: -1, gamma: 2}");
      ok = false;
    } else {
      const YamlNode& first = points->items[0];
      std::vector<std::string> names;
      if (!first.isMap() || first.keys.empty()) {
        r.typeError(first, what + "[0]", "a map of variable values such as {alpha: -1, gamma: 2}");
        ok = false;
      } else {
        for (const auto& k : first.keys) {
          if (!isIdentifier(k.text) || reservedName(k.text)) {
            r.error("protocol.name",
                    fmt::format("'{}' is not a valid variable name", printableText(k.text)),
                    r.at(k.line, k.column), "use letters, digits and '_', starting with a letter");
            ok = false;
          } else if (declared.count(k.text)) {
            r.error("protocol.space-duplicate",
                    fmt::format("'{}' is declared both as a space variable and in points", k.text),
                    r.at(k.line, k.column), "declare each variable once: in points or as a list");
            ok = false;
          }
          names.push_back(k.text);
        }
      }
      if (ok) {
        std::vector<std::vector<Level>> columns(names.size());
        std::vector<std::vector<const YamlNode*>> columnNodes(names.size());
        std::set<std::vector<std::string>> tuples;
        for (std::size_t p = 0; p < points->items.size(); ++p) {
          const YamlNode& pt = points->items[p];
          std::string ptWhat = fmt::format("{}[{}]", what, p);
          if (!pt.isMap()) {
            r.typeError(pt, ptWhat, "a map of variable values");
            ok = false;
            continue;
          }
          for (const auto& k : pt.keys) {
            if (std::find(names.begin(), names.end(), k.text) == names.end()) {
              r.error(
                  "protocol.points",
                  fmt::format("{} sets '{}', which the first point does not", ptWhat,
                              printableText(k.text)),
                  r.at(k.line, k.column),
                  fmt::format("every point sets the same variables: {}", fmt::join(names, ", ")));
              ok = false;
            }
          }
          std::vector<std::string> tuple;
          for (std::size_t v = 0; v < names.size(); ++v) {
            const YamlNode* value = pt.find(names[v]);
            if (!value) {
              r.error(
                  "protocol.points", fmt::format("{} does not set '{}'", ptWhat, names[v]),
                  r.at(pt),
                  fmt::format("every point sets the same variables: {}", fmt::join(names, ", ")));
              ok = false;
              continue;
            }
            auto level = readLevel(r, *value, ptWhat + "." + names[v]);
            if (!level) {
              ok = false;
              continue;
            }
            tuple.push_back(level->isText ? "t:" + level->text
                                          : formatNumber(normaliseNumber(level->number)));
            columns[v].push_back(*level);
            columnNodes[v].push_back(value);
          }
          if (ok && !tuples.insert(tuple).second) {
            r.error("protocol.space-duplicate", fmt::format("{} repeats an earlier point", ptWhat),
                    r.at(pt), "each point must be different; remove the repeat");
            ok = false;
          }
        }
        if (ok) {
          // Distinct values per variable (first-appearance order) and each point's indices.
          pointsFactor.levels = points->items.size();
          pointsFactor.levelIndex.assign(pointsFactor.levels,
                                         std::vector<std::size_t>(names.size()));
          for (std::size_t v = 0; v < names.size() && ok; ++v) {
            SpaceVariable var;
            var.name = names[v];
            var.loc = r.at(first.keys[v].line, first.keys[v].column);
            var.isText = columns[v][0].isText;
            for (std::size_t p = 0; p < columns[v].size(); ++p) {
              const Level& l = columns[v][p];
              if (l.isText != var.isText) {
                r.error("protocol.space-mixed",
                        fmt::format("{} mixes numbers and text in '{}'", what, names[v]),
                        r.at(*columnNodes[v][p]),
                        "make every value a number, or quote them all to make them text");
                ok = false;
                break;
              }
              std::size_t index = 0;
              if (var.isText) {
                auto it = std::find(var.labels.begin(), var.labels.end(), l.text);
                index = std::size_t(it - var.labels.begin());
                if (it == var.labels.end()) var.labels.push_back(l.text);
              } else {
                double n = normaliseNumber(l.number);
                auto it = std::find(var.numbers.begin(), var.numbers.end(), n);
                index = std::size_t(it - var.numbers.begin());
                if (it == var.numbers.end()) var.numbers.push_back(n);
              }
              pointsFactor.levelIndex[p][v] = index;
            }
            pointsFactor.variables.push_back(var.name);
            pointVars.push_back(std::move(var));
          }
        }
      }
    }
  }

  // zip groups.
  std::vector<std::vector<std::string>> groups;
  std::set<std::string> zipped;
  if (zip) {
    std::string what = "stimuli.space.zip";
    std::vector<const YamlNode*> groupNodes;
    if (zip->isSequence() && !zip->items.empty() && zip->items[0].isScalar())
      groupNodes.push_back(zip);
    else if (zip->isSequence() && !zip->items.empty())
      for (const auto& g : zip->items) groupNodes.push_back(&g);
    if (groupNodes.empty()) {
      r.typeError(*zip, what, "a list of variable names, or a list of such lists");
      ok = false;
    }
    for (const YamlNode* g : groupNodes) {
      if (!g->isSequence() || g->items.size() < 2) {
        r.typeError(*g, what, "a list of two or more variable names");
        ok = false;
        continue;
      }
      std::vector<std::string> group;
      std::size_t length = 0;
      std::string firstName;
      for (const YamlNode& n : g->items) {
        if (!n.isScalar()) {
          r.typeError(n, what, "a variable name");
          ok = false;
          continue;
        }
        const SpaceVariable* var = space.find(n.value);
        if (!var) {
          std::vector<std::string> names;
          for (const auto& v : space.variables) names.push_back(v.name);
          bool inPoints = std::any_of(pointVars.begin(), pointVars.end(),
                                      [&](const SpaceVariable& v) { return v.name == n.value; });
          r.error("protocol.unknown-variable",
                  inPoints ? fmt::format("'{}' is set by points and cannot also be zipped", n.value)
                           : fmt::format("zip names '{}', which is not a space variable",
                                         printableText(n.value)),
                  r.at(n), inPoints ? "points already vary their variables together"
                                    : suggestion(n.value, names).empty()
                                          ? std::string("declare it as a list in stimuli.space")
                                          : suggestion(n.value, names));
          ok = false;
          continue;
        }
        if (!zipped.insert(n.value).second) {
          r.error("protocol.zip", fmt::format("'{}' appears in more than one zip group", n.value),
                  r.at(n), "each variable can be zipped with others only once");
          ok = false;
          continue;
        }
        if (group.empty()) {
          length = var->size();
          firstName = var->name;
        } else if (var->size() != length) {
          r.error(
              "protocol.zip",
              fmt::format("zipped variables need equally long lists: {} has {} values, {} has {}",
                          firstName, length, var->name, var->size()),
              r.at(n), "zipped variables advance together, so give them the same number of values");
          ok = false;
        }
        group.push_back(n.value);
      }
      groups.push_back(std::move(group));
    }
  }
  if (!ok) {
    // The space is unusable, but its names stay known for the blocks that refer to them.
    for (auto& v : pointVars) space.variables.push_back(std::move(v));
    space.factors.clear();
    return;
  }

  // Factors in file order; insert the points variables at their position.
  std::vector<SpaceVariable> ordered;
  std::vector<SpaceFactor> factors;
  std::set<std::size_t> placedGroups;
  bool pointsPlaced = false;
  auto placePoints = [&] {
    if (pointsPlaced || !points) return;
    pointsPlaced = true;
    for (auto& v : pointVars) ordered.push_back(std::move(v));
    factors.push_back(pointsFactor);
  };
  for (std::size_t i = 0; i < space.variables.size(); ++i) {
    if (points && pointsPosition < position[i]) placePoints();
    SpaceVariable& var = space.variables[i];
    ordered.push_back(var);
    std::size_t g = 0;
    while (g < groups.size() &&
           std::find(groups[g].begin(), groups[g].end(), var.name) == groups[g].end())
      ++g;
    if (g == groups.size()) {
      factors.push_back({{var.name}, var.size(), {}});
    } else if (placedGroups.insert(g).second) {
      factors.push_back({groups[g], var.size(), {}});
    }
  }
  placePoints();
  space.variables = std::move(ordered);
  space.factors = std::move(factors);

  std::uint64_t size = space.size();
  if (size > kMaxStimuli) {
    std::string count = size == ~std::uint64_t(0) ? std::string("more than 10^19")
                                                   : fmt::format("{}", size);
    r.error(
        "protocol.space-too-large",
        fmt::format("the stimulus space has {} points; at most {} are allowed", count, kMaxStimuli),
        r.at(*node),
        "use fewer values, or zip/points instead of crossing every variable with every other");
  }
  (void)where;
}

void readDefinitions(Reader& r, const YamlNode* node, StimuliSpec& stimuli,
                     detail::StimulusTemplate& tmpl) {
  const SpaceSpec& space = stimuli.space;
  for (std::size_t i = 0; i < space.variables.size(); ++i)
    r.addName(space.variables[i].name, {i, space.variables[i].isText});
  if (!node || node->isNull()) return;
  if (!node->isMap()) {
    r.typeError(*node, "stimuli.define", "a map of names and values (name: expression)");
    return;
  }
  for (std::size_t k = 0; k < node->keys.size(); ++k) {
    const YamlNode::Key& key = node->keys[k];
    core::FileLoc loc = r.at(key.line, key.column);
    std::string what = "stimuli.define." + key.text;
    if (!isIdentifier(key.text)) {
      r.error("protocol.name", fmt::format("'{}' is not a valid name", printableText(key.text)),
              loc, "use letters, digits and '_', starting with a letter, e.g. `k_total`");
      continue;
    }
    if (space.find(key.text)) {
      r.error("protocol.define",
              fmt::format("'{}' is already a space variable", key.text), loc,
              "give the definition another name, or remove one of them");
      continue;
    }
    auto value = r.number(node->items[k], what, true);
    if (!value) continue;
    Expression expr = value->expr ? std::move(*value->expr)
                                  : *Expression::parse(formatNumber(value->value), nullptr);
    if (!value->expr) expr.bind({});
    stimuli.definitions.push_back({key.text, expr.canonical(), loc});
    tmpl.definitions.push_back(std::move(expr));
    r.addName(key.text, {space.variables.size() + tmpl.definitions.size() - 1, false});
  }
}

}  // namespace apparatus::protocols
