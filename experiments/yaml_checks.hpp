// The checks every hand-written YAML file of a lab shares (display profiles, observer models):
// errors that name the file, line and column, mappings where mappings belong, and keys that
// must be plain names from a known list, with a "did you mean" for a misspelt one. Protocol
// files have their own reader (protocols/reader.hpp), which collects every problem at once.
#pragma once

#include "core/error.hpp"
#include "protocols/suggest.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <string>
#include <vector>

namespace apparatus::experiments {

class YamlChecks {
 public:
  // `prefix` begins every error code ("display-profile", "observer").
  YamlChecks(std::string file, std::string prefix)
      : m_file(std::move(file)), m_prefix(std::move(prefix)) {}

  const std::string& file() const { return m_file; }

  core::FileLoc loc(const YAML::Node& node) const {
    YAML::Mark mark = node.Mark();
    if (mark.is_null()) return {m_file, 0, 0};
    return {m_file, mark.line + 1, mark.column + 1};
  }

  [[noreturn]] void fail(const YAML::Node& node, const std::string& code,
                         const std::string& message, const std::string& hint = {}) const {
    throw core::Error(m_prefix + "." + code, message, loc(node), hint);
  }

  // The document in `source`: a YAML syntax error becomes PREFIX.syntax at its place, an empty
  // document PREFIX.empty with `emptyHint`.
  YAML::Node load(const std::string& source, const std::string& syntaxHint,
                  const std::string& what, const std::string& emptyHint) const {
    YAML::Node root;
    try {
      root = YAML::Load(source);
    } catch (const YAML::ParserException& e) {
      throw core::Error(m_prefix + ".syntax", e.msg,
                        core::FileLoc{m_file, e.mark.line + 1, e.mark.column + 1}, syntaxHint);
    }
    if (!root || root.IsNull())
      throw core::Error(m_prefix + ".empty", fmt::format("the {} is empty", what), {m_file, 0, 0},
                        emptyHint);
    return root;
  }

  void requireMap(const YAML::Node& node, const std::string& what) const {
    if (!node.IsMap())
      fail(node, "type", fmt::format("{} must be a mapping of keys to values", what));
  }

  // Every key of `map` must be one of `known`; fails on the first that is not. A tagged, empty
  // or composite key ("!x: 1", "? [a]: 1") is no name at all.
  void checkKeys(const YAML::Node& map, const std::string& where,
                 const std::vector<std::string>& known) const {
    const std::string knownList = fmt::format("known keys {}: {}", where, fmt::join(known, ", "));
    for (const auto& entry : map) {
      if (!entry.first.IsScalar())
        fail(entry.first, "type", fmt::format("keys {} must be plain names", where), knownList);
      const std::string& key = entry.first.Scalar();
      if (std::find(known.begin(), known.end(), key) != known.end()) continue;
      const std::string best = protocols::closestMatch(key, known);
      fail(entry.first, "unknown-key", fmt::format("unknown key '{}' {}", key, where),
           best.empty() ? knownList : fmt::format("did you mean '{}'?", best));
    }
  }

  std::string text(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) fail(node, "type", fmt::format("{} must be text", what));
    return node.Scalar();
  }

 private:
  std::string m_file;
  std::string m_prefix;
};

}  // namespace apparatus::experiments
