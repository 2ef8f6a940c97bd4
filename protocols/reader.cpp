#include "protocols/reader.hpp"

namespace apparatus::protocols {

std::string Range::text() const {
  bool noLo = std::isinf(lo), noHi = std::isinf(hi);
  if (noLo && noHi) return "(-inf, inf)";
  std::string left = noLo ? "(-inf" : fmt::format("{}{}", loOpen ? "(" : "[", formatNumber(lo));
  std::string right = noHi ? "inf)" : fmt::format("{}{}", formatNumber(hi), hiOpen ? ")" : "]");
  return left + ", " + right;
}

core::FileLoc Reader::exprLoc(const YamlNode& node, std::size_t offset) const {
  core::FileLoc loc = at(node);
  if (node.value.find('\n') != std::string::npos) return loc;
  // Leading blanks are not part of a plain scalar; quoted ones start one column later.
  loc.column += int(offset) + (node.plain ? 0 : 1);
  return loc;
}

void Reader::typeError(const YamlNode& node, const std::string& what, const std::string& expected) {
  error("protocol.type", fmt::format("{} must be {}, got {}", what, expected, node.describe()),
        at(node), fmt::format("write {} here (docs/protocols.md lists every setting)", expected));
}

void Reader::rangeError(const YamlNode& node, const std::string& what, double value,
                        const Range& range) {
  error("protocol.range",
        fmt::format("{} = {} is out of range {}", what, formatNumber(value), range.text()),
        at(node), fmt::format("use a value in {}", range.text()));
}

std::optional<Reader::NumberValue> Reader::number(const YamlNode& node, const std::string& what,
                                                  bool allowVariables) {
  if (node.isNull()) {
    error("protocol.missing-value", fmt::format("{} has no value", what), at(node),
          "write a number after the colon");
    return std::nullopt;
  }
  if (!node.isScalar()) {
    typeError(node, what, "a number");
    return std::nullopt;
  }
  const std::string& text = node.value;
  if (auto n = parseNumber(text)) return NumberValue{*n, std::nullopt};

  Expression::ParseError pe;
  auto expr = Expression::parse(text, &pe);
  if (!expr) {
    error("protocol.expression",
          fmt::format("{} is not a number or an expression: {}", what, pe.message),
          exprLoc(node, pe.offset),
          "write a number such as 0.5, or an expression of numbers and space variables such "
          "as `(1 - ratio_n) * k_total`");
    return std::nullopt;
  }
  if (expr->isConstant()) {
    double v = expr->evaluateConstant();
    if (!std::isfinite(v)) {
      error("protocol.expression",
            fmt::format("{} = {} does not give a finite number", what, expr->canonical()),
            at(node), "check for a division by zero");
      return std::nullopt;
    }
    return NumberValue{v, std::nullopt};
  }
  if (!allowVariables) {
    // A lone word is more likely meant as text than as a variable.
    bool lone = expr->names().size() == 1 && isIdentifier(text);
    error("protocol.expression",
          lone ? fmt::format("{} must be a number, got '{}'", what, text)
               : fmt::format("{} cannot use variables ('{}')", what, expr->names()[0]),
          lone ? at(node) : exprLoc(node, expr->nameOffset(0)),
          lone ? "write a number here"
               : "only the stimulus blocks (material, shape, ...) can depend on the space; "
                 "write a number here");
    return std::nullopt;
  }
  bool ok = true;
  std::vector<std::size_t> slots;
  std::vector<std::string> known;
  for (const auto& [name, info] : m_names)
    if (!info.text) known.push_back(name);
  for (std::size_t i = 0; i < expr->names().size(); ++i) {
    const std::string& name = expr->names()[i];
    auto it = m_names.find(name);
    core::FileLoc loc = exprLoc(node, expr->nameOffset(i));
    if (it == m_names.end()) {
      std::string hint = closestMatch(name, known);
      if (!hint.empty()) hint = fmt::format("did you mean '{}'?", hint);
      else if (known.empty())
        hint = "declare it under stimuli.space (values to vary) or stimuli.define";
      else hint = fmt::format("known variables: {}", fmt::join(known, ", "));
      error("protocol.unknown-variable", fmt::format("unknown variable '{}' in {}", name, what),
            loc, hint);
      ok = false;
    } else if (it->second.text) {
      error("protocol.text-variable",
            fmt::format("'{}' is a text variable and cannot be used in arithmetic", name), loc,
            fmt::format("use it as ${{{}}} in a file name or a kind, or give it numeric values",
                        name));
      ok = false;
    } else {
      slots.push_back(it->second.slot);
    }
  }
  if (!ok) return std::nullopt;
  expr->bind(slots);
  return NumberValue{0, std::move(*expr)};
}

std::optional<std::string> Reader::text(const YamlNode& node, const std::string& what,
                                        TextRule rule) {
  if (node.isNull()) {
    error("protocol.missing-value", fmt::format("{} has no value", what), at(node),
          "write the text after the colon");
    return std::nullopt;
  }
  if (!node.isScalar()) {
    typeError(node, what, rule == TextRule::Identifier ? "a name" : "text");
    return std::nullopt;
  }
  constexpr std::size_t kMaxText = 20000;
  if (node.value.size() > kMaxText) {
    error("protocol.range", fmt::format("{} is longer than {} characters", what, kMaxText),
          at(node), "shorten the text");
    return std::nullopt;
  }
  if (rule == TextRule::Identifier && !isIdentifier(node.value)) {
    error("protocol.name",
          fmt::format("{} = '{}' is not a valid name", what, printableText(node.value)),
          at(node), "use letters, digits and '_', starting with a letter, e.g. `glossy`");
    return std::nullopt;
  }
  if (rule == TextRule::Line && node.value.find('\n') != std::string::npos) {
    error("protocol.type", fmt::format("{} must fit on one line", what), at(node),
          "remove the line breaks");
    return std::nullopt;
  }
  return node.value;
}

std::optional<bool> Reader::boolean(const YamlNode& node, const std::string& what) {
  if (node.isScalar()) {
    const std::string& v = node.value;
    if (v == "true" || v == "True" || v == "TRUE") return true;
    if (v == "false" || v == "False" || v == "FALSE") return false;
  }
  error("protocol.type", fmt::format("{} must be true or false, got {}", what, node.describe()),
        at(node), "write true or false");
  return std::nullopt;
}

std::optional<TextTemplate> Reader::textTemplate(const YamlNode& node, const std::string& what,
                                                 bool allowVariables) {
  if (!node.isScalar()) {
    typeError(node, what, "text");
    return std::nullopt;
  }
  const std::string& s = node.value;
  TextTemplate out;
  std::size_t pos = 0;
  while (pos < s.size()) {
    std::size_t open = s.find("${", pos);
    if (open == std::string::npos) {
      out.pieces.push_back({s.substr(pos), -1});
      break;
    }
    if (open > pos) out.pieces.push_back({s.substr(pos, open - pos), -1});
    core::FileLoc loc = exprLoc(node, open);
    if (!allowVariables) {
      error("protocol.template", fmt::format("{} cannot use ${{...}} variables", what), loc,
            "only file names and kinds in the stimulus blocks can depend on the space");
      return std::nullopt;
    }
    std::size_t close = s.find('}', open);
    if (close == std::string::npos) {
      error("protocol.template", fmt::format("'${{' in {} is never closed", what), loc,
            "write ${name} with the name of a space variable");
      return std::nullopt;
    }
    std::string name = s.substr(open + 2, close - open - 2);
    long index = -1;
    std::vector<std::string> names;
    if (m_space) {
      for (std::size_t i = 0; i < m_space->variables.size(); ++i) {
        names.push_back(m_space->variables[i].name);
        if (m_space->variables[i].name == name) index = long(i);
      }
    }
    if (index < 0) {
      std::string hint = closestMatch(name, names);
      hint = !hint.empty() ? fmt::format("did you mean '{}'?", hint)
             : names.empty() ? std::string("declare it under stimuli.space")
                             : fmt::format("space variables: {}", fmt::join(names, ", "));
      error("protocol.unknown-variable",
            fmt::format("unknown variable '{}' in {}", printableText(name), what),
            exprLoc(node, open + 2), hint);
      return std::nullopt;
    }
    out.pieces.push_back({s.substr(open, close - open + 1), index});
    pos = close + 1;
  }
  return out;
}

void Reader::bindNumber(detail::NumberBinding binding) {
  APPARATUS_CHECK(m_tmpl != nullptr);
  m_tmpl->numbers.push_back(std::move(binding));
}

void Reader::bindText(detail::TextBinding binding) {
  APPARATUS_CHECK(m_tmpl != nullptr);
  m_tmpl->texts.push_back(std::move(binding));
}

void Reader::addCheck(core::FileLoc loc,
                      std::function<std::optional<Problem>(StimulusParams&)> fn) {
  APPARATUS_CHECK(m_tmpl != nullptr);
  m_tmpl->checks.push_back({std::move(loc), std::move(fn)});
}

}  // namespace apparatus::protocols
