#include "protocols/evaluator.hpp"

#include "protocols/space.hpp"
#include "protocols/stimulus_spec.hpp"

#include <fmt/format.h>

#include <cmath>

namespace apparatus::protocols {


Evaluator::Evaluator(const Protocol& protocol)
    : m_protocol(protocol), m_tmpl(*protocol.stimuli.compiled) {
  m_env.assign(protocol.stimuli.space.variables.size() + m_tmpl.definitions.size(), 0.0);
  m_textCache.resize(m_tmpl.texts.size());
}

std::size_t Evaluator::slotCount() const {
  return m_tmpl.definitions.size() + m_tmpl.numbers.size() + m_tmpl.texts.size() +
         m_tmpl.checks.size();
}

bool Evaluator::dependsOnSpace() const {
  return !m_tmpl.numbers.empty() || !m_tmpl.texts.empty();
}

void Evaluator::apply(const std::vector<std::size_t>& levels, StimulusParams& params,
                      std::vector<Failure>* failures) {
  const SpaceSpec& space = m_protocol.stimuli.space;
  const std::size_t nVars = space.variables.size();
  for (std::size_t i = 0; i < nVars; ++i) {
    const SpaceVariable& v = space.variables[i];
    m_env[i] = v.isText ? double(levels[i]) : v.numbers[levels[i]];
  }
  auto fail = [&](std::size_t id, const core::FileLoc& loc, Problem problem) {
    if (failures) failures->push_back({id, loc, std::move(problem)});
  };
  auto point = [&] { return describePoint(space, levels); };

  std::size_t id = 0;
  bool definitionFailed = false;
  for (std::size_t d = 0; d < m_tmpl.definitions.size(); ++d, ++id) {
    double value = m_tmpl.definitions[d].evaluate(m_env);
    if (!std::isfinite(value)) {
      definitionFailed = true;
      const Definition& def = m_protocol.stimuli.definitions[d];
      fail(id, def.loc,
           {"protocol.expression",
            fmt::format("stimuli.define.{} = {} does not give a finite number at {}", def.name,
                        def.expression, point()),
            "check for a division by zero at this point of the space"});
    }
    m_env[nVars + d] = value;
  }
  for (const auto& b : m_tmpl.numbers) {
    double value = b.expr.evaluate(m_env);
    std::size_t myId = id++;
    if (!std::isfinite(value)) {
      // A definition that already failed here explains this; say it once.
      if (definitionFailed) continue;
      fail(myId, b.loc,
           {"protocol.expression",
            fmt::format("{} = {} does not give a finite number at {}", b.path, b.expr.canonical(),
                        point()),
            "check for a division by zero at this point of the space"});
      continue;
    }
    value = normaliseNumber(value);
    bool inRange =
        (b.loOpen ? value > b.lo : value >= b.lo) && (b.hiOpen ? value < b.hi : value <= b.hi);
    if (!inRange) {
      fail(myId, b.loc,
           {"protocol.range",
            fmt::format("{} = {} is out of range {} at {}", b.path, formatNumber(value),
                        b.rangeText, point()),
            fmt::format("`{}` must stay in {} at every point of the space; change the expression "
                        "or the space's values",
                        b.expr.canonical(), b.rangeText)});
      continue;
    }
    if (b.integer && value != std::floor(value)) {
      fail(
          myId, b.loc,
          {"protocol.type",
           fmt::format("{} = {} is not a whole number at {}", b.path, formatNumber(value), point()),
           fmt::format("`{}` must give whole numbers at every point of the space",
                       b.expr.canonical())});
      continue;
    }
    b.set(params, value);
  }
  for (std::size_t t = 0; t < m_tmpl.texts.size(); ++t) {
    const auto& b = m_tmpl.texts[t];
    std::size_t myId = id++;
    std::string text;
    for (const auto& piece : b.text.pieces) {
      if (piece.variable < 0) {
        text += piece.text;
        continue;
      }
      const SpaceVariable& v = space.variables[std::size_t(piece.variable)];
      std::size_t level = levels[std::size_t(piece.variable)];
      text += v.isText ? v.labels[level] : formatNumber(v.numbers[level]);
    }
    auto [it, inserted] = m_textCache[t].try_emplace(text);
    if (inserted) it->second.problem = b.prepare(text, it->second.resolved);
    if (it->second.problem) {
      Problem p = *it->second.problem;
      p.message += fmt::format(" (at {})", point());
      fail(myId, b.loc, std::move(p));
      continue;
    }
    b.set(params, text, it->second.resolved);
  }
}

void Evaluator::check(StimulusParams& params, const std::vector<std::size_t>* levels,
                      std::vector<Failure>* failures) {
  std::size_t id = m_tmpl.definitions.size() + m_tmpl.numbers.size() + m_tmpl.texts.size();
  for (const auto& c : m_tmpl.checks) {
    std::size_t myId = id++;
    auto problem = c.check(params);
    if (!problem || !failures) continue;
    if (levels)
      problem->message += fmt::format(" at {}", describePoint(m_protocol.stimuli.space, *levels));
    failures->push_back({myId, c.loc, std::move(*problem)});
  }
}

std::vector<double> Evaluator::definitionValues() const {
  std::size_t n = m_protocol.stimuli.space.variables.size();
  return std::vector<double>(m_env.begin() + long(n), m_env.end());
}

}  // namespace apparatus::protocols
