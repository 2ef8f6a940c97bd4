// expand(): one StimulusSpec per point of the space, with a stable id and seed.
#include "protocols/diagnostics.hpp"
#include "protocols/evaluator.hpp"
#include "protocols/space.hpp"
#include "protocols/stimulus_spec.hpp"

#include "core/rng.hpp"
#include "core/sha256.hpp"

#include <fmt/format.h>

#include <unordered_set>

namespace apparatus::protocols {

namespace {

constexpr std::size_t kMaxSlug = 80;

// Lower-case [a-z0-9._] with '-' for anything else, no leading/trailing or doubled '-'.
std::string slugify(const std::string& text, std::size_t maxLength) {
  std::string out;
  for (char c : text) {
    char l = (c >= 'A' && c <= 'Z') ? char(c - 'A' + 'a') : c;
    bool keep = (l >= 'a' && l <= 'z') || (l >= '0' && l <= '9') || l == '.' || l == '_';
    if (keep) out += l;
    else if (!out.empty() && out.back() != '-') out += '-';
    if (out.size() >= maxLength) break;
  }
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out.empty() ? "x" : out;
}

// 4 significant digits, '-' written as 'm' so that it cannot be read as a separator.
std::string slugNumber(double v) {
  std::string s = fmt::format("{:.4g}", v);
  std::string out;
  for (char c : s) {
    if (c == '-') out += 'm';
    else if (c != '+') out += c;
  }
  return out;
}

}  // namespace

std::string stimulusSlug(const SpaceSpec& space, const std::map<std::string, double>& coords) {
  std::string slug;
  for (const auto& v : space.variables) {
    auto it = coords.find(v.name);
    if (it == coords.end()) continue;
    std::string value;
    if (v.isText) {
      std::size_t level = std::size_t(it->second);
      value = level < v.labels.size() ? slugify(v.labels[level], 24) : "x";
    } else {
      value = slugNumber(it->second);
    }
    std::string part = slugify(v.name, 24) + "-" + value;
    if (!slug.empty() && slug.size() + 1 + part.size() > kMaxSlug) break;
    if (!slug.empty()) slug += '_';
    slug += part;
  }
  return slug.empty() ? "stimulus" : slug.substr(0, kMaxSlug);
}

void expandEach(const Protocol& protocol, const std::function<void(const StimulusSpec&)>& visit) {
  APPARATUS_CHECK(protocol.stimuli.compiled != nullptr);
  const SpaceSpec& space = protocol.stimuli.space;
  Evaluator evaluator(protocol);
  std::vector<Evaluator::Failure> failures;
  std::unordered_set<std::uint64_t> ids;  // hash64 of each id: 8 bytes per stimulus
  for (SpaceWalker w(space); !w.done(); w.next()) {
    StimulusSpec spec;
    spec.protocolName = protocol.name;
    spec.protocolHash = protocol.hash;
    spec.index = std::size_t(w.index());
    spec.stimulus = protocol.stimuli.base;
    // What the noise target is measured over: the frames as the experiment shows them.
    spec.stimulus.render.shownOver = protocol.display.background;
    evaluator.apply(w.levels(), spec.stimulus, &failures);
    evaluator.check(spec.stimulus, &w.levels(), &failures);
    if (!failures.empty()) {
      // load() checked every point; this happens only when files changed since.
      std::vector<Diagnostic> diagnostics;
      for (auto& f : failures)
        diagnostics.push_back({f.problem.code, f.problem.message, f.loc, f.problem.hint});
      throw ProtocolError(std::move(diagnostics));
    }
    nlohmann::json numeric = nlohmann::json::object();
    nlohmann::json labels = nlohmann::json::object();
    for (std::size_t i = 0; i < space.variables.size(); ++i) {
      const SpaceVariable& v = space.variables[i];
      std::size_t level = w.levels()[i];
      if (v.isText) {
        spec.space[v.name] = double(level);
        spec.labels[v.name] = v.labels[level];
        labels[v.name] = v.labels[level];
      } else {
        spec.space[v.name] = v.numbers[level];
        numeric[v.name] = v.numbers[level];
      }
    }
    std::vector<double> derived = evaluator.definitionValues();
    for (std::size_t d = 0; d < derived.size(); ++d)
      spec.derived[protocol.stimuli.definitions[d].name] = normaliseNumber(derived[d]);

    spec.params = {{"space", numeric}, {"labels", labels}, {"stimulus", toJson(spec.stimulus)}};
    spec.id =
        stimulusSlug(space, spec.space) + "-" + core::sha256Hex(spec.params.dump()).substr(0, 8);
    if (!ids.insert(core::hash64(spec.id)).second) {
      throw core::Error("protocol.id-collision",
                        fmt::format("two stimuli of {} got the same id {}", protocol.name, spec.id),
                        protocol.stimuli.loc,
                        "two points of the space give identical stimuli; make the space's values "
                        "differ in what they change");
    }
    spec.seed = core::deriveSeed(protocol.seed, spec.id);
    visit(spec);
  }
}

std::vector<StimulusSpec> expand(const Protocol& protocol) {
  std::vector<StimulusSpec> out;
  std::uint64_t n = protocol.stimuli.space.size();
  if (n <= kMaxStimuli) out.reserve(std::size_t(n));
  expandEach(protocol, [&](const StimulusSpec& s) { out.push_back(s); });
  return out;
}

}  // namespace apparatus::protocols
