// Helpers shared by the protocol tests.
#pragma once

#include "protocols/diagnostics.hpp"
#include "protocols/protocol.hpp"

#include <catch2/catch.hpp>

#include <fstream>
#include <string>

namespace apparatus::test {

inline std::string sourcePath(const std::string& relative) {
  return std::string(APPARATUS_SOURCE_DIR) + "/" + relative;
}

inline protocols::LoadOptions testOptions() {
  protocols::LoadOptions o;
  o.assetsDir = sourcePath("assets");
  return o;
}

inline void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// A small valid protocol to vary in tests: procedural light, so no files are needed.
inline std::string tinyProtocol(
    const std::string& stimuliExtra = "",
    const std::string& material =
        "{model: hazy-gloss, alpha_n: 0.04, alpha_w: 0.2, k_n: 0.5, k_w: 0.4}") {
  return "apparatus: 1\nname: tiny\nstimuli:\n" + stimuliExtra + "  material: " + material +
         "\n  shape: {kind: sphere}\n  lighting: {kind: procedural, preset: studio}\n"
         "experiment:\n  task: rating\n  scales:\n    - {name: glossy, left: matte, right: "
         "glossy}\n";
}

inline protocols::Protocol loadText(const std::string& text, const std::string& folder = ".") {
  return protocols::loadFromString(text, "test.yaml", folder, testOptions());
}

// The problems of an invalid protocol, as "line:col code message" lines.
inline std::string problemsOf(const std::string& text, const std::string& folder = ".") {
  try {
    loadText(text, folder);
  } catch (const protocols::ProtocolError& e) {
    std::string out;
    for (const auto& d : e.diagnostics())
      out += std::to_string(d.loc.line) + ":" + std::to_string(d.loc.column) + " " + d.code + " " +
             d.message + "\n";
    return out;
  }
  return "ok";
}

}  // namespace apparatus::test
