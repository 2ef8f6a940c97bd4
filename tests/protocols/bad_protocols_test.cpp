// Every malformed protocol in tests/data/protocols/bad/ fails to load with exactly the problems
// its .expected file lists (text, location, code and hint), and none crashes or hangs.
#include "protocol_test_support.hpp"

#include "core/file_io.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>

using namespace apparatus;
using namespace apparatus::protocols;

namespace fs = std::filesystem;

namespace {

const std::string kBadDir = std::string(APPARATUS_TEST_DATA) + "/protocols/bad";

void replaceAll(std::string& s, const std::string& from, const std::string& to) {
  if (from.empty()) return;
  for (std::size_t pos = s.find(from); pos != std::string::npos;
       pos = s.find(from, pos + to.size()))
    s.replace(pos, from.size(), to);
}

// What loading reports, with the machine-specific folders replaced by ${DIR} and ${ASSETS}.
std::string report(const fs::path& file) {
  LoadOptions options = test::testOptions();
  options.displayName = file.filename().string();
  try {
    load(file, options);
  } catch (const ProtocolError& e) {
    std::string out = e.formatAll();
    replaceAll(out, fs::weakly_canonical(kBadDir).string(), "${DIR}");
    replaceAll(out, fs::weakly_canonical(test::sourcePath("assets")).string(), "${ASSETS}");
    for (const auto& d : e.diagnostics()) {
      INFO(d.format());
      CHECK(!d.hint.empty());  // every problem says what to do next
      CHECK(d.code.rfind("protocol.", 0) == 0);
    }
    return out;
  }
  return "(loaded without error)\n";
}

}  // namespace

TEST_CASE("malformed protocols report exactly the expected problems", "[protocols][bad]") {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(kBadDir))
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  CHECK(files.size() >= 30);
  // Regenerating the expectations is a deliberate act: APPARATUS_UPDATE_EXPECTED=1, then review.
  bool update = std::getenv("APPARATUS_UPDATE_EXPECTED") != nullptr;
  for (const auto& file : files) {
    SECTION(file.filename().string()) {
      auto start = std::chrono::steady_clock::now();
      std::string actual = report(file);
      double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      // A guard against a parse that runs away (refusing huge-list.yaml's 630 KB only after
      // reading it all, or in more than linear time, would take minutes), not a speed test:
      // 0.26 s in a release build here, 3.0 s in a ThreadSanitizer build with the other core
      // busy, which the old bound of 2 s failed.
      CHECK(seconds < 20.0);
      fs::path expectedFile = file;
      expectedFile.replace_extension(".expected");
      if (update) core::writeFileAtomic(expectedFile, actual);
      REQUIRE(fs::exists(expectedFile));
      CHECK(actual == core::readFile(expectedFile));
    }
  }
}

TEST_CASE("every problem is reported at once", "[protocols][bad]") {
  std::string text = test::tinyProtocol(
      "  space:\n    r: [0.2, 0.4]\n",
      "{model: hazy-gloss, alpha_n: 0, alpha_ww: 0.2, k_n: rr, k_w: 0.4}");
  text += "display: {background: 2, viewing_distance_cm: far}\n";
  CHECK(test::problemsOf(text) ==
        "6:13 protocol.missing-key missing required key 'alpha_w' in stimuli.material\n"
        "6:42 protocol.range stimuli.material.alpha_n = 0 is out of range (0, 1]\n"
        "6:45 protocol.unknown-key unknown key 'alpha_ww' in stimuli.material\n"
        "6:65 protocol.unknown-variable unknown variable 'rr' in stimuli.material.k_n\n"
        "13:23 protocol.range display.background = 2 is out of range [0, 1]\n"
        "13:47 protocol.expression display.viewing_distance_cm must be a number, got 'far'\n");
}
