// Reading typed settings out of a YamlNode tree, reporting every problem with its location.
//
// `Block<T>` reads one map of the file into the struct T: each call names a key, the member it
// fills and the allowed range; keys never asked for are reported as unknown, with the closest
// known key as a suggestion. Inside the stimulus blocks (where `access` is set) a numeric value
// may be an expression of the space's variables: it then becomes a binding evaluated per point
// instead of a constant. Used only inside protocols/.
#pragma once

#include "protocols/diagnostics.hpp"
#include "protocols/enum_names.hpp"
#include "protocols/expression.hpp"
#include "protocols/stimulus_template.hpp"
#include "protocols/suggest.hpp"
#include "protocols/yaml_tree.hpp"

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace apparatus::protocols {

enum class Need { Optional, Required };

// User text shortened and without control characters, for messages.
inline std::string printableText(const std::string& s) {
  std::string out = s.size() > 60 ? s.substr(0, 57) + "..." : s;
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  return out;
}
enum class TextRule { Free, Identifier, Line };

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool loOpen = false, hiOpen = false;

  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range leftOpen(double lo, double hi) { return {lo, hi, true, false}; }  // (lo, hi]
  static Range open(double lo, double hi) { return {lo, hi, true, true}; }
  static Range any() { return {}; }
  bool contains(double v) const {
    if (!std::isfinite(v)) return false;
    if (loOpen ? !(v > lo) : !(v >= lo)) return false;
    if (hiOpen ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
  std::string text() const;
};

class Reader {
 public:
  struct Name {
    std::size_t slot = 0;
    bool text = false;
  };

  Reader(Diagnostics& diagnostics, std::string file, PathContext paths)
      : m_diag(diagnostics), m_file(std::move(file)), m_paths(std::move(paths)) {}

  Diagnostics& diag() { return m_diag; }
  const std::string& file() const { return m_file; }
  const PathContext& paths() const { return m_paths; }
  core::FileLoc at(const YamlNode& n) const { return {m_file, n.line, n.column}; }
  core::FileLoc at(int line, int column) const { return {m_file, line, column}; }
  void error(std::string code, std::string message, core::FileLoc loc, std::string hint) {
    m_diag.error(std::move(code), std::move(message), std::move(loc), std::move(hint));
  }

  // The stimulus context: names usable in expressions and the template collecting bindings.
  void setStimulusContext(const SpaceSpec* space, detail::StimulusTemplate* tmpl) {
    m_space = space;
    m_tmpl = tmpl;
  }
  void addName(const std::string& name, Name info) { m_names[name] = info; }
  const SpaceSpec* space() const { return m_space; }
  detail::StimulusTemplate* stimulusTemplate() { return m_tmpl; }

  struct NumberValue {
    double value = 0;
    std::optional<Expression> expr;  // set (and bound) when the value depends on the space
  };
  // A number or an expression. With allowVariables false, only numbers and constant
  // expressions are accepted. `what` names the setting in messages ("stimuli.material.k_n").
  std::optional<NumberValue> number(const YamlNode& node, const std::string& what,
                                    bool allowVariables);
  std::optional<std::string> text(const YamlNode& node, const std::string& what, TextRule rule);
  std::optional<bool> boolean(const YamlNode& node, const std::string& what);
  // Text with ${variable} references (space variables only). Without allowVariables a "${"
  // is an error.
  std::optional<TextTemplate> textTemplate(const YamlNode& node, const std::string& what,
                                           bool allowVariables);
  // Reports "`what` must be <expected>, got <node>".
  void typeError(const YamlNode& node, const std::string& what, const std::string& expected);
  void rangeError(const YamlNode& node, const std::string& what, double value, const Range& range);

  void bindNumber(detail::NumberBinding binding);
  void bindText(detail::TextBinding binding);
  void addCheck(core::FileLoc loc, std::function<std::optional<Problem>(StimulusParams&)> fn);

 private:
  core::FileLoc exprLoc(const YamlNode& node, std::size_t offset) const;

  Diagnostics& m_diag;
  std::string m_file;
  PathContext m_paths;
  const SpaceSpec* m_space = nullptr;
  detail::StimulusTemplate* m_tmpl = nullptr;
  std::map<std::string, Name> m_names;
};

// The state shared by the views of one map.
struct BlockState {
  const YamlNode* node = nullptr;  // the map, or nullptr when absent
  std::string path;                // "stimuli.material"
  core::FileLoc loc;               // the map, or where it would be
  std::vector<std::string> known;
  bool finished = false;
};

template <typename T>
class Block {
 public:
  using Access = std::function<T&(StimulusParams&)>;

  Block(Reader& reader, const YamlNode* node, std::string path, std::string pointer, T& target,
        Access access, core::FileLoc where)
      : m_r(reader), m_target(target), m_access(std::move(access)), m_pointer(std::move(pointer)) {
    m_st = std::make_shared<BlockState>();
    m_st->path = std::move(path);
    m_st->loc = std::move(where);
    if (node && node->isMap()) {
      m_st->node = node;
      m_st->loc = reader.at(*node);
      m_given = true;
    } else if (node && node->isNull()) {
      m_st->loc = reader.at(*node);
      m_given = true;
    } else if (node) {
      reader.typeError(*node, m_st->path, "a map of settings (key: value lines)");
    }
  }

  bool present() const { return m_st->node != nullptr; }
  // The key was written (as a map, or with nothing after the colon).
  bool given() const { return m_given; }
  bool has(const char* key) const { return m_st->node && m_st->node->find(key); }
  const core::FileLoc& loc() const { return m_st->loc; }
  const std::string& path() const { return m_st->path; }
  const std::string& pointer() const { return m_pointer; }
  T& target() { return m_target; }
  const Access& access() const { return m_access; }
  Reader& reader() { return m_r; }
  bool inStimuli() const { return bool(m_access); }

  // Marks `key` as known and returns its value node (nullptr when absent).
  const YamlNode* get(const char* key) {
    m_st->known.emplace_back(key);
    return m_st->node ? m_st->node->find(key) : nullptr;
  }
  core::FileLoc keyLoc(const char* key) const {
    if (!m_st->node) return m_st->loc;
    std::size_t i = m_st->node->indexOf(key);
    if (i == std::string_view::npos) return m_st->loc;
    return m_r.at(m_st->node->keys[i].line, m_st->node->keys[i].column);
  }
  std::string qualified(const char* key) const {
    return m_st->path.empty() ? std::string(key) : m_st->path + "." + key;
  }
  std::string where() const {
    return m_st->path.empty() ? std::string("at the top level") : "in " + m_st->path;
  }
  void missing(const char* key, const std::string& sample) {
    m_r.error("protocol.missing-key", fmt::format("missing required key '{}' {}", key, where()),
              m_st->loc, fmt::format("add `{}: {}`", key, sample));
  }

  // ----- typed values

  void number(const char* key, double T::*member, Range range, Need need = Need::Optional) {
    const YamlNode* v = get(key);
    if (!v) {
      if (need == Need::Required) missing(key, "<number in " + range.text() + ">");
      return;
    }
    auto nv = m_r.number(*v, qualified(key), inStimuli());
    if (!nv) return;
    if (nv->expr) {
      Access acc = m_access;
      bindNumber(key, *v, std::move(*nv->expr), range, false,
                 [acc, member](StimulusParams& p, double x) { acc(p).*member = x; });
      return;
    }
    if (!range.contains(nv->value)) return m_r.rangeError(*v, qualified(key), nv->value, range);
    m_target.*member = nv->value;
  }

  void integer(const char* key, int T::*member, int lo, int hi, Need need = Need::Optional) {
    const YamlNode* v = get(key);
    Range range = Range::closed(lo, hi);
    if (!v) {
      if (need == Need::Required) missing(key, fmt::format("<whole number in [{}, {}]>", lo, hi));
      return;
    }
    auto nv = m_r.number(*v, qualified(key), inStimuli());
    if (!nv) return;
    if (nv->expr) {
      Access acc = m_access;
      bindNumber(key, *v, std::move(*nv->expr), range, true,
                 [acc, member](StimulusParams& p, double x) { acc(p).*member = int(x); });
      return;
    }
    if (!wholeNumber(*v, key, nv->value)) return;
    if (!range.contains(nv->value)) return m_r.rangeError(*v, qualified(key), nv->value, range);
    m_target.*member = int(nv->value);
  }

  // Seeds: any whole number in [0, 2^64 - 1] written as digits; an expression must stay
  // within [0, 2^53] (where doubles are exact).
  void seed(const char* key, std::uint64_t T::*member) {
    const YamlNode* v = get(key);
    if (!v) return;
    if (v->isScalar()) {
      const std::string& s = v->value;
      bool digits = !s.empty() && s.size() <= 20 &&
                    s.find_first_not_of("0123456789") == std::string::npos;
      if (digits) {
        std::uint64_t value = 0;
        bool overflow = false;
        for (char c : s) {
          std::uint64_t d = std::uint64_t(c - '0');
          if (value > (std::numeric_limits<std::uint64_t>::max() - d) / 10) overflow = true;
          value = value * 10 + d;
        }
        if (overflow) {
          m_r.error("protocol.range", fmt::format("{} = {} is too large", qualified(key), s),
                    m_r.at(*v), "a seed is a whole number in [0, 18446744073709551615]");
          return;
        }
        m_target.*member = value;
        return;
      }
    }
    auto nv = m_r.number(*v, qualified(key), inStimuli());
    if (!nv) return;
    Range range = Range::closed(0, 9007199254740992.0);
    if (nv->expr) {
      Access acc = m_access;
      bindNumber(key, *v, std::move(*nv->expr), range, true,
                 [acc, member](StimulusParams& p, double x) { acc(p).*member = std::uint64_t(x); });
      return;
    }
    if (!wholeNumber(*v, key, nv->value)) return;
    if (!range.contains(nv->value)) return m_r.rangeError(*v, qualified(key), nv->value, range);
    m_target.*member = std::uint64_t(nv->value);
  }

  void boolean(const char* key, bool T::*member) {
    const YamlNode* v = get(key);
    if (!v) return;
    if (auto b = m_r.boolean(*v, qualified(key))) m_target.*member = *b;
  }

  void text(const char* key, std::string T::*member, Need need = Need::Optional,
            TextRule rule = TextRule::Free) {
    const YamlNode* v = get(key);
    if (!v) {
      if (need == Need::Required) missing(key, "<text>");
      return;
    }
    if (auto t = m_r.text(*v, qualified(key), rule)) m_target.*member = *t;
  }

  // One of the names of enum E. With allowTemplate, "${variable}" picks it per point.
  template <typename E>
  void choice(const char* key, E T::*member, Need need = Need::Optional,
              bool allowTemplate = false) {
    const YamlNode* v = get(key);
    if (!v) {
      if (need == Need::Required)
        missing(key, fmt::format("<{}>", fmt::join(enumNames<E>(), " | ")));
      return;
    }
    if (allowTemplate && inStimuli() && v->isScalar() && v->value.find("${") != std::string::npos) {
      auto tmpl = m_r.textTemplate(*v, qualified(key), true);
      if (!tmpl) return;
      Access acc = m_access;
      std::string what = qualified(key);
      bindText(
          key, *v, std::move(*tmpl),
          [what](const std::string& s, std::filesystem::path&) -> std::optional<Problem> {
            if (parseEnum<E>(s)) return std::nullopt;
            return Problem{"protocol.unknown-value",
                           fmt::format("{} = '{}' is not one of: {}", what, printableText(s),
                                       fmt::join(enumNames<E>(), ", ")),
                           suggestion(s, enumNames<E>())};
          },
          [acc, member](StimulusParams& p, const std::string& s, const std::filesystem::path&) {
            acc(p).*member = *parseEnum<E>(s);
          });
      return;
    }
    if (auto e = enumValue<E>(*v, key)) m_target.*member = *e;
  }

  // Reads the value of `key` as an enum without storing it (for discriminators).
  template <typename E>
  std::optional<E> discriminator(const char* key, Need need, std::optional<E> fallback) {
    const YamlNode* v = get(key);
    if (!v) {
      if (need == Need::Required) {
        missing(key, fmt::format("<{}>", fmt::join(enumNames<E>(), " | ")));
        return std::nullopt;
      }
      return fallback;
    }
    if (v->isScalar() && v->value.find("${") != std::string::npos) {
      m_r.error("protocol.fixed-key",
                fmt::format("{} cannot depend on the stimulus space", qualified(key)),
                m_r.at(*v),
                "it decides which other keys apply, so it must be the same for every stimulus; "
                "vary the settings inside it instead");
      return std::nullopt;
    }
    return enumValue<E>(*v, key);
  }

  void file(const char* key, FileRef T::*member, Need need = Need::Optional,
            bool allowTemplate = false) {
    const YamlNode* v = get(key);
    if (!v) {
      if (need == Need::Required) missing(key, "<path of a file>");
      return;
    }
    if (!v->isScalar() || v->value.empty()) {
      m_r.typeError(*v, qualified(key), "the path of a file");
      return;
    }
    auto tmpl = m_r.textTemplate(*v, qualified(key), allowTemplate && inStimuli());
    if (!tmpl) return;
    core::FileLoc loc = m_r.at(*v);
    if (!tmpl->isConstant()) {
      Access acc = m_access;
      PathContext paths = m_r.paths();
      bindText(
          key, *v, std::move(*tmpl),
          [paths](const std::string& s, std::filesystem::path& resolved) {
            return paths.resolve(s, resolved);
          },
          [acc, member, loc](StimulusParams& p, const std::string& s,
                             const std::filesystem::path& resolved) {
            FileRef& ref = acc(p).*member;
            ref.written = s;
            ref.resolved = resolved;
            ref.loc = loc;
          });
      return;
    }
    FileRef ref;
    ref.written = tmpl->canonical();
    ref.loc = loc;
    if (auto problem = m_r.paths().resolve(ref.written, ref.resolved)) {
      m_r.error(problem->code, problem->message, loc, problem->hint);
      return;
    }
    m_target.*member = std::move(ref);
  }

  // [x, y, z]; with allowScalar a single number stands for all three.
  void triple(const char* key, std::array<double, 3> T::*member, Range range, bool allowScalar) {
    const YamlNode* v = get(key);
    if (!v) return;
    std::string what = qualified(key);
    if (v->isScalar() && allowScalar) {
      auto nv = m_r.number(*v, what, inStimuli());
      if (!nv) return;
      if (nv->expr) {
        Access acc = m_access;
        bindNumber(key, *v, std::move(*nv->expr), range, false,
                   [acc, member](StimulusParams& p, double x) { acc(p).*member = {x, x, x}; });
        return;
      }
      if (!range.contains(nv->value)) return m_r.rangeError(*v, what, nv->value, range);
      m_target.*member = {nv->value, nv->value, nv->value};
      return;
    }
    if (!v->isSequence() || v->items.size() != 3) {
      m_r.typeError(*v, what,
                    allowScalar ? "a number or a list of 3 numbers" : "a list of 3 numbers");
      return;
    }
    for (int i = 0; i < 3; ++i) {
      const YamlNode& item = v->items[i];
      std::string itemWhat = fmt::format("{}[{}]", what, i);
      auto nv = m_r.number(item, itemWhat, inStimuli());
      if (!nv) continue;
      if (nv->expr) {
        Access acc = m_access;
        bindElement(key, i, item, std::move(*nv->expr), range,
                    [acc, member, i](StimulusParams& p, double x) { (acc(p).*member)[i] = x; });
        continue;
      }
      if (!range.contains(nv->value)) {
        m_r.rangeError(item, itemWhat, nv->value, range);
        continue;
      }
      (m_target.*member)[i] = nv->value;
    }
  }

  // A nested map stored in member `member`.
  template <typename U>
  Block<U> child(const char* key, U T::*member, Need need = Need::Optional) {
    const YamlNode* v = get(key);
    if (!v && need == Need::Required) missing(key, "{...}");
    typename Block<U>::Access acc;
    if (m_access) {
      Access outer = m_access;
      acc = [outer, member](StimulusParams& p) -> U& { return outer(p).*member; };
    }
    return Block<U>(m_r, v, qualified(key), m_pointer + "/" + key, m_target.*member, acc,
                    keyLoc(key));
  }

  // The same map, read into a member struct (a flat key set spread over nested structs).
  template <typename U>
  Block<U> view(U T::*member) {
    typename Block<U>::Access acc;
    if (m_access) {
      Access outer = m_access;
      acc = [outer, member](StimulusParams& p) -> U& { return outer(p).*member; };
    }
    Block<U> b(m_r, nullptr, m_st->path, m_pointer, m_target.*member, acc, m_st->loc);
    b.shareState(m_st, m_given);
    return b;
  }

  // Keys that exist in the schema but do nothing here: reported when present.
  void unused(std::initializer_list<const char*> keys, const std::string& why,
              const std::string& hint) {
    for (const char* key : keys) {
      const YamlNode* v = get(key);
      if (!v) continue;
      m_r.error("protocol.unused-key", fmt::format("'{}' has no effect {}", key, why), keyLoc(key),
                hint);
    }
  }

  // Reports every key of the map that no call asked for.
  void finish() {
    if (m_st->finished || !m_st->node) return;
    m_st->finished = true;
    const YamlNode& node = *m_st->node;
    for (const auto& k : node.keys) {
      bool isKnown = false;
      for (const auto& known : m_st->known)
        if (known == k.text) isKnown = true;
      if (isKnown) continue;
      std::vector<std::string> candidates;
      for (const auto& known : m_st->known)
        if (std::find(candidates.begin(), candidates.end(), known) == candidates.end())
          candidates.push_back(known);
      std::string hint = suggestion(k.text, candidates);
      if (hint.empty()) hint = "this block takes no keys; remove it";
      else if (hint.rfind("expected", 0) == 0)
        hint = fmt::format("keys allowed {}: {}", where(), fmt::join(candidates, ", "));
      m_r.error("protocol.unknown-key",
                fmt::format("unknown key '{}' {}", printableText(k.text), where()),
                m_r.at(k.line, k.column), hint);
    }
  }

  void shareState(std::shared_ptr<BlockState> st, bool given) {
    m_st = std::move(st);
    m_given = given;
  }

  template <typename E>
  std::optional<E> enumValue(const YamlNode& v, const char* key) {
    if (!v.isScalar()) {
      m_r.typeError(v, qualified(key), fmt::format("one of: {}", fmt::join(enumNames<E>(), ", ")));
      return std::nullopt;
    }
    auto e = parseEnum<E>(v.value);
    if (!e) {
      m_r.error("protocol.unknown-value",
                fmt::format("{} = '{}' is not one of: {}", qualified(key), printableText(v.value),
                            fmt::join(enumNames<E>(), ", ")),
                m_r.at(v), suggestion(v.value, enumNames<E>()));
    }
    return e;
  }

 private:
  bool wholeNumber(const YamlNode& v, const char* key, double value) {
    if (value != std::floor(value)) {
      m_r.error("protocol.type", fmt::format("{} must be a whole number, got {}", qualified(key),
                                             formatNumber(value)),
                m_r.at(v), "write a whole number such as 1, 24 or 512");
      return false;
    }
    return true;
  }

  void bindNumber(const char* key, const YamlNode& v, Expression expr, Range range, bool integer,
                  std::function<void(StimulusParams&, double)> set) {
    detail::NumberBinding b;
    b.path = qualified(key);
    b.pointer = m_pointer + "/" + key;
    b.loc = m_r.at(v);
    b.expr = std::move(expr);
    b.lo = range.lo;
    b.hi = range.hi;
    b.loOpen = range.loOpen;
    b.hiOpen = range.hiOpen;
    b.rangeText = range.text();
    b.integer = integer;
    b.set = std::move(set);
    m_r.bindNumber(std::move(b));
  }

  void bindElement(const char* key, int i, const YamlNode& v, Expression expr, Range range,
                   std::function<void(StimulusParams&, double)> set) {
    detail::NumberBinding b;
    b.path = fmt::format("{}[{}]", qualified(key), i);
    b.pointer = fmt::format("{}/{}/{}", m_pointer, key, i);
    b.loc = m_r.at(v);
    b.expr = std::move(expr);
    b.lo = range.lo;
    b.hi = range.hi;
    b.loOpen = range.loOpen;
    b.hiOpen = range.hiOpen;
    b.rangeText = range.text();
    b.set = std::move(set);
    m_r.bindNumber(std::move(b));
  }

  void bindText(const char* key, const YamlNode& v, TextTemplate tmpl,
                decltype(detail::TextBinding::prepare) prepare,
                decltype(detail::TextBinding::set) set) {
    detail::TextBinding b;
    b.path = qualified(key);
    b.pointer = m_pointer + "/" + key;
    b.loc = m_r.at(v);
    b.text = std::move(tmpl);
    b.prepare = std::move(prepare);
    b.set = std::move(set);
    m_r.bindText(std::move(b));
  }

  Reader& m_r;
  T& m_target;
  Access m_access;
  std::string m_pointer;
  std::shared_ptr<BlockState> m_st;
  bool m_given = false;
};

}  // namespace apparatus::protocols
