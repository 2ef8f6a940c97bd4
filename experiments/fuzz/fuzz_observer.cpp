// libFuzzer target: any bytes as a simulated-observer model (the YAML file `apparatus run
// --observer` reads). A crash, a sanitizer report, or any exception other than a user error
// (core::Error with an observer.* code) is a finding.
//
// Properties checked on every model that loads, for two simulated participants and a few
// trials, with every feature the model names set to values in [-10, 10]:
//  - each rating lies in [0, 1] (never NaN), one per scale of the model;
//  - P(choose position 1) lies in [0, 1] and choose() gives 0 or 1;
//  - the participant's draws are finite, the noise SD not negative.
#include "core/error.hpp"
#include "experiments/observer.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

using namespace apparatus;

namespace {

[[noreturn]] void finding(const char* what, double value) {
  std::fprintf(stderr, "fuzz_observer: %s (%.17g)\n", what, value);
  std::abort();
}

void checkModel(const experiments::ObserverModel& model) {
  std::vector<std::string> scales;
  std::map<std::string, double> low, high;
  int k = 0;
  auto add = [&](const std::string& feature) {
    low.emplace(feature, -10.0 + 3.7 * (k % 6));
    high.emplace(feature, 10.0 - 2.9 * (k % 7));
    ++k;
  };
  for (const auto& s : model.scales) {
    scales.push_back(s.name);
    for (const auto& [feature, weight] : s.weights) add(feature);
  }
  if (model.choice) add(model.choice->variable);
  for (std::uint64_t seed : {1ull, 0x9e3779b97f4a7c15ull}) {
    const experiments::SimulatedObserver observer(model, seed);
    if (!(observer.noiseSd() >= 0 && std::isfinite(observer.noiseSd())))
      finding("the participant's noise SD is negative or not finite", observer.noiseSd());
    for (const auto& s : model.scales)
      if (!std::isfinite(observer.bias(s.name)))
        finding("a scale bias is not finite", observer.bias(s.name));
    for (int trial = 0; trial < 4; ++trial) {
      if (!scales.empty()) {
        const auto ratings = observer.rate(scales, trial % 2 ? high : low, trial);
        if (ratings.size() != scales.size())
          finding("one rating per scale was not given", double(ratings.size()));
        for (double r : ratings)
          if (!(r >= 0 && r <= 1)) finding("a rating outside [0, 1]", r);
      }
      if (model.choice) {
        const double p = observer.probabilitySecond(low, high);
        if (!(p >= 0 && p <= 1)) finding("P(choose position 1) outside [0, 1]", p);
        const int chosen = observer.choose(high, low, trial);
        if (chosen != 0 && chosen != 1) finding("a choice other than 0 or 1", chosen);
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    checkModel(experiments::parseObserverModel(text, "fuzz-observer.yaml"));
  } catch (const core::Error& e) {
    if (e.code().rfind("observer.", 0) != 0) finding("an error outside observer.*", 0);
  }
  return 0;
}
