// libFuzzer target: any bytes as an OpenEXR file, through the header probe and the full reader
// (the path every EXR stimulus, environment map and `apparatus info` takes). A crash, a
// sanitizer report, an allocation beyond the fuzzer's limit, or any exception other than a user
// error (core::Error) is a finding.
//
// Properties checked on every file that reads:
//  - the image keeps within the limits it was read with;
//  - every channel plane holds width x height values;
//  - the probe, when it succeeds, reports the same size and channel count.
#include "core/error.hpp"
#include "core/exr_io.hpp"
#include "fuzz_limits.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string_view>

using namespace apparatus;

namespace {

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "fuzz_exr: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const core::ImageLimits limits = fuzz::fuzzImageLimits();
  std::optional<core::ImageInfo> info;
  try {
    info = core::probeExrMemory(bytes, "fuzz.exr");
  } catch (const core::Error& e) {
    if (e.code().rfind("image.", 0) != 0) finding("a probe error outside image.*");
  }
  try {
    core::Image image = core::readExrMemory(bytes, "fuzz.exr", limits);
    if (image.width() < 1 || image.height() < 1 || image.width() > limits.maxWidth ||
        image.height() > limits.maxHeight || image.channelCount() < 1 ||
        image.channelCount() > limits.maxChannels)
      finding("an image outside the limits it was read with");
    for (int c = 0; c < image.channelCount(); ++c)
      if (image.channel(c).size() != std::size_t(image.width()) * std::size_t(image.height()))
        finding("a channel plane of the wrong size");
    if (info && (info->width != image.width() || info->height != image.height() ||
                 int(info->channels.size()) != image.channelCount()))
      finding("the probe and the reader disagree on the size or the channels");
  } catch (const core::Error& e) {
    if (e.code().rfind("image.", 0) != 0) finding("a read error outside image.*");
  }
  return 0;
}
