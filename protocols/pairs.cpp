#include "protocols/pairs.hpp"

#include <fmt/format.h>

#include <unordered_map>

namespace apparatus::protocols {

namespace {

long expectedMember(const ExperimentSpec& e, const std::map<std::string, double>& a,
                    const std::map<std::string, double>& b) {
  if (e.correct.choose == CorrectChoice::None) return -1;
  auto ia = a.find(e.correct.variable), ib = b.find(e.correct.variable);
  if (ia == a.end() || ib == b.end() || ia->second == ib->second) return -1;
  bool firstLower = ia->second < ib->second;
  bool wantLower = e.correct.choose == CorrectChoice::Lower;
  return firstLower == wantLower ? 0 : 1;
}

// A text key for a coordinate map (numbers in round-trip form; -0 is written as 0, since the
// coordinates compare equal and an expression such as `-1 * 0` gives -0).
std::string key(const std::map<std::string, double>& c) {
  std::string out;
  for (const auto& [name, value] : c)
    out += fmt::format("{}={};", name, value == 0.0 ? 0.0 : value);
  return out;
}

}  // namespace

std::vector<StimulusPair> formPairs(const ExperimentSpec& e,
                                    const std::vector<std::map<std::string, double>>& coords) {
  std::vector<StimulusPair> pairs;
  if (e.pairs.kind == PairingKind::AllPairs) {
    for (std::size_t j = 1; j < coords.size(); ++j)
      for (std::size_t i = 0; i < j; ++i) {
        StimulusPair p{i, j, -1};
        long m = expectedMember(e, coords[i], coords[j]);
        p.expected = m < 0 ? -1 : long(m == 0 ? i : j);
        pairs.push_back(p);
      }
    return pairs;
  }
  std::unordered_map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < coords.size(); ++i) index.emplace(key(coords[i]), i);
  for (std::size_t i = 0; i < coords.size(); ++i) {
    std::map<std::string, double> partner = coords[i];
    bool isReference = true;
    for (const auto& [name, value] : e.pairs.reference) {
      auto it = partner.find(name);
      if (it == partner.end())
        throw core::Error(
            "protocol.pairs",
            fmt::format("stimulus {} has no coordinate '{}' for the reference", i, name), {},
            "the stimulus set does not belong to this protocol's space");
      if (it->second != value) isReference = false;
      it->second = value;
    }
    if (isReference) continue;
    auto found = index.find(key(partner));
    if (found == index.end())
      throw core::Error("protocol.pairs",
                        fmt::format("stimulus {} has no reference stimulus ({}) in the set", i,
                                    key(partner)),
                        {}, "generate the whole stimulus set, including the reference stimuli");
    StimulusPair p{found->second, i, -1};
    long m = expectedMember(e, coords[found->second], coords[i]);
    p.expected = m < 0 ? -1 : long(m == 0 ? found->second : i);
    pairs.push_back(p);
  }
  return pairs;
}

}  // namespace apparatus::protocols
