// libFuzzer target: any bytes as a PNG file, through the header probe and the full reader with
// and without sRGB decoding (the path of every PNG frame a session shows). A crash, a sanitizer
// report, an allocation beyond the fuzzer's limit, a longjmp through a destructor, or any
// exception other than a user error (core::Error) is a finding.
//
// Properties checked on every file that reads:
//  - the image keeps within the limits; it has 1 to 4 channels named Y, YA, RGB or RGBA;
//  - every value lies in [0, 1] (a PNG holds code / (2^bits - 1));
//  - the probe reports the same size.
#include "core/error.hpp"
#include "core/png_io.hpp"
#include "fuzz_limits.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string_view>

using namespace apparatus;

namespace {

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "fuzz_png: %s\n", what);
  std::abort();
}

void checkImage(const core::Image& image, const core::ImageLimits& limits,
                const std::optional<core::ImageInfo>& info) {
  if (image.width() < 1 || image.height() < 1 || image.width() > limits.maxWidth ||
      image.height() > limits.maxHeight)
    finding("an image outside the limits it was read with");
  const auto& names = image.channelNames();
  const bool known = names == std::vector<std::string>{"Y"} ||
                     names == std::vector<std::string>{"Y", "A"} ||
                     names == std::vector<std::string>{"R", "G", "B"} ||
                     names == std::vector<std::string>{"R", "G", "B", "A"};
  if (!known) finding("unexpected channel names");
  for (int c = 0; c < image.channelCount(); ++c)
    for (float v : image.channel(c))
      if (!(v >= 0.0f && v <= 1.0f)) finding("a value outside [0, 1]");
  if (info && (info->width != image.width() || info->height != image.height()))
    finding("the probe and the reader disagree on the size");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const core::ImageLimits limits = fuzz::fuzzImageLimits();
  std::optional<core::ImageInfo> info;
  try {
    info = core::probePngMemory(bytes, "fuzz.png");
  } catch (const core::Error& e) {
    if (e.code().rfind("image.", 0) != 0) finding("a probe error outside image.*");
  }
  for (bool decode : {false, true}) {
    try {
      core::PngReadOptions options;
      options.decodeSrgb = decode;
      checkImage(core::readPngMemory(bytes, "fuzz.png", options, limits), limits, info);
    } catch (const core::Error& e) {
      if (e.code().rfind("image.", 0) != 0) finding("a read error outside image.*");
    }
    if (size > 4096) break;  // the second pass only decodes again; keep large inputs fast
  }
  return 0;
}
