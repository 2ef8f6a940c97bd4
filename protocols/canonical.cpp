// The canonical form of a protocol and its hash: what the protocol means, not how it is typed.
#include "protocols/enum_names.hpp"
#include "protocols/stimulus_spec.hpp"
#include "protocols/stimulus_template.hpp"

#include "core/sha256.hpp"

namespace apparatus::protocols {

using nlohmann::json;

namespace {

json num(double v) { return normaliseNumber(v); }

json spaceJson(const SpaceSpec& space) {
  json variables = json::array();
  for (const auto& v : space.variables) {
    json values = json::array();
    if (v.isText) for (const auto& l : v.labels) values.push_back(l);
    else for (double n : v.numbers) values.push_back(num(n));
    variables.push_back({{"name", v.name}, {"text", v.isText}, {"values", values}});
  }
  json factors = json::array();
  for (const auto& f : space.factors) {
    json factor = {{"variables", f.variables}};
    if (!f.levelIndex.empty()) factor["points"] = f.levelIndex;
    factors.push_back(factor);
  }
  return {{"variables", variables}, {"factors", factors}};
}

}  // namespace

json toJson(const ExperimentSpec& e) {
  json j = {{"task", toString(e.task)},
            {"repetitions", e.repetitions},
            {"order", toString(e.order)},
            {"loop_animation", e.loopAnimation}};
  if (e.task == TaskKind::Rating) {
    json scales = json::array();
    for (const auto& s : e.scales)
      scales.push_back(
          {{"name", s.name}, {"left", s.left}, {"right", s.right}, {"question", s.question}});
    j["scales"] = scales;
  } else {
    j["question"] = e.question;
    json pairs = {{"kind", toString(e.pairs.kind)}, {"sides", toString(e.pairs.sides)}};
    if (e.pairs.kind == PairingKind::Reference) {
      json ref = json::object();
      for (const auto& [k, v] : e.pairs.reference) ref[k] = num(v);
      pairs["reference"] = ref;
    }
    j["pairs"] = pairs;
    j["correct"] = {{"choose", toString(e.correct.choose)}, {"variable", e.correct.variable}};
    j["presentation"] = toString(e.presentation);
    j["feedback"] = e.feedback;
  }
  json blocks = {{"kind", toString(e.blocks.kind)}, {"order", toString(e.blocks.order)}};
  if (e.blocks.kind == BlockKind::Variable) blocks["variable"] = e.blocks.variable;
  if (e.blocks.kind == BlockKind::Count) blocks["count"] = e.blocks.count;
  j["blocks"] = blocks;
  j["practice"] = {{"trials", e.practice.trials},
                   {"selection", toString(e.practice.selection)},
                   {"feedback", e.practice.feedback}};
  j["breaks"] = {{"every", e.breaks.every}, {"min_seconds", num(e.breaks.minSeconds)}};
  j["durations"] = {{"fixation_ms", num(e.durations.fixationMs)},
                    {"presentation_ms", num(e.durations.presentationMs)},
                    {"isi_ms", num(e.durations.isiMs)},
                    {"response_window_ms", num(e.durations.responseWindowMs)},
                    {"iti_ms", num(e.durations.itiMs)}};
  j["keys"] = {{"left", e.keys.left}, {"right", e.keys.right}, {"next", e.keys.next}};
  j["texts"] = {{"instructions", e.texts.instructions},
                {"practice", e.texts.practice},
                {"break", e.texts.breakText},
                {"end", e.texts.end}};
  return j;
}

json toJson(const DisplaySpec& d) {
  return {{"viewing_distance_cm", num(d.viewingDistanceCm)},
          {"stimulus_deg", num(d.stimulusDeg)},
          {"background", num(d.background)},
          {"profile", d.profile.written},
          {"monitor", d.monitor},
          {"fullscreen", d.fullscreen}};
}

json canonicalJson(const Protocol& p) {
  json blocks = toJson(p.stimuli.base);
  // Values that depend on the space appear as their expression (or file-name template).
  if (p.stimuli.compiled) {
    for (const auto& b : p.stimuli.compiled->numbers) {
      blocks[json::json_pointer(b.pointer)] = "=" + b.expr.canonical();
    }
    for (const auto& b : p.stimuli.compiled->texts) {
      blocks[json::json_pointer(b.pointer)] = "=" + b.text.canonical();
    }
  }
  json define = json::array();
  for (const auto& d : p.stimuli.definitions)
    define.push_back({{"name", d.name}, {"expr", d.expression}});
  return {
      {"apparatus", p.formatVersion},
      {"name", p.name},
      {"title", p.title},
      {"description", p.description},
      {"seed", p.seed},
      {"stimuli", {{"space", spaceJson(p.stimuli.space)}, {"define", define}, {"blocks", blocks}}},
      {"experiment", toJson(p.experiment)},
      {"display", toJson(p.display)}};
}

std::string protocolHash(const Protocol& protocol) {
  return core::sha256Hex(canonicalJson(protocol).dump());
}

}  // namespace apparatus::protocols
