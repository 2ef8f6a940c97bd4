// libFuzzer target: any bytes as a display profile (the YAML file `apparatus run --display` and
// `apparatus calibrate` read). A crash, a sanitizer report, or any exception other than a user
// error (core::Error with a display-profile.* code) is a finding.
//
// Properties checked on every profile that loads, for each of the three channels:
//  - encode(v) is a code value in [0, 1] for v in [0, 1], and response(encode(v)) gives v back
//    (to 1e-6: the inverse the shader applies really inverts the measured response);
//  - response(c) lies in [0, 1] and does not decrease with c;
//  - the shader's inverse table holds 256 codes in [0, 1] that do not decrease;
//  - sizes in degrees become a positive, finite number of pixels.
#include "core/error.hpp"
#include "experiments/display_profile.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

using namespace apparatus;

namespace {

[[noreturn]] void finding(const char* what, int channel, double value) {
  std::fprintf(stderr, "fuzz_display_profile: %s (channel %d, value %.17g)\n", what, channel,
               value);
  std::abort();
}

void checkProfile(const experiments::DisplayProfile& p) {
  for (int ch = 0; ch < 3; ++ch) {
    double previous = -1;
    for (int i = 0; i <= 64; ++i) {
      const double x = i / 64.0;
      const double code = p.encode(ch, x);
      if (!(code >= 0 && code <= 1)) finding("encode() left [0, 1]", ch, x);
      const double back = p.response(ch, code);
      if (!(std::abs(back - x) <= 1e-6)) finding("response(encode(v)) != v", ch, x);
      const double r = p.response(ch, x);
      if (!(r >= 0 && r <= 1)) finding("response() left [0, 1]", ch, x);
      if (r < previous) finding("response() decreased", ch, x);
      previous = r;
    }
    const auto table = p.inverseTable(ch, 256);
    for (std::size_t i = 0; i < table.size(); ++i) {
      if (!(table[i] >= 0.0f && table[i] <= 1.0f))
        finding("inverse table left [0, 1]", ch, double(i));
      if (i > 0 && table[i] < table[i - 1]) finding("inverse table decreased", ch, double(i));
    }
  }
  const double pixels = p.degreesToPixels(10);
  if (!(pixels > 0 && std::isfinite(pixels)))
    finding("degreesToPixels(10) is not positive", 0, pixels);
  (void)experiments::toJson(p);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    checkProfile(experiments::parseDisplayProfile(text, "fuzz-profile.yaml"));
  } catch (const core::Error& e) {
    if (e.code().rfind("display-profile.", 0) != 0)
      finding("an error outside display-profile.*", 0, 0);
  }
  return 0;
}
