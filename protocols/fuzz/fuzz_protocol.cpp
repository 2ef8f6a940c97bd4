// libFuzzer target: any bytes as a protocol file. A crash, a sanitizer report, an uncaught
// exception other than a user error, or a broken invariant (InternalError) is a finding.
//
// Properties checked on every input that loads:
//  - expand() works and gives unique ids (for spaces small enough to expand quickly);
//  - the canonical JSON, re-hashed, equals the protocol's hash (load() computed it once);
//  - 2AFC pairs can be formed from the expansion.
#include "protocols/diagnostics.hpp"
#include "protocols/pairs.hpp"
#include "protocols/protocol.hpp"
#include "protocols/stimulus_spec.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

namespace fs = std::filesystem;
using namespace apparatus;

namespace {

// A folder with a few files a protocol may name, so that valid file references exist.
const fs::path& fixtureFolder() {
  static const fs::path folder = [] {
    fs::path dir = fs::temp_directory_path() / "apparatus-fuzz-protocol";
    fs::create_directories(dir / "images");
    for (const char* name :
         {"a.png", "b.png", "images/a.png", "images/b.png", "m.obj", "p.csv", "e.exr"})
      std::ofstream(dir / name) << "x";
    return dir;
  }();
  return folder;
}

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "fuzz_protocol: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  protocols::LoadOptions options;
  try {
    protocols::Protocol p = protocols::loadFromString(text, "fuzz.yaml", fixtureFolder(), options);
    if (protocols::protocolHash(p) != p.hash) finding("the hash of a loaded protocol changed");
    if (p.stimuli.space.size() <= 256) {
      std::vector<protocols::StimulusSpec> stimuli = protocols::expand(p);
      if (stimuli.size() != p.stimuli.space.size()) finding("expand() gave the wrong count");
      std::set<std::string> ids;
      std::vector<std::map<std::string, double>> coords;
      for (const auto& s : stimuli) {
        if (!ids.insert(s.id).second) finding("two stimuli share an id");
        coords.push_back(s.space);
      }
      if (p.experiment.task == protocols::TaskKind::TwoAfc)
        (void)protocols::formPairs(p.experiment, coords);
    }
  } catch (const protocols::ProtocolError& e) {
    if (e.diagnostics().empty()) finding("a ProtocolError without diagnostics");
  } catch (const core::Error&) {
    // A user error outside the protocol text (e.g. a file that changed): fine.
  }
  return 0;
}
