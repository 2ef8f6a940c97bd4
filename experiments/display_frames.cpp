#include "experiments/display_frames.hpp"

#include "core/error.hpp"

#include "core/color.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace apparatus::experiments {

namespace {

// Code values by linear value on a 2^16 grid: v in [0, 1] maps to entry round(v * 65535). The
// decision levels are the midpoints between consecutive decoded codes; the smallest gap between
// two decoded codes (0.0003 between codes 0 and 1) is 20 grid steps, so a value decoded from a
// code always lands on its own code.
struct SrgbEncoder {
  std::array<std::uint8_t, 65536> table{};
  SrgbEncoder() {
    std::array<double, 256> decoded{};
    for (int c = 0; c < 256; ++c) decoded[std::size_t(c)] = core::srgbToLinear(c / 255.0);
    int code = 0;
    for (int i = 0; i < 65536; ++i) {
      const double v = i / 65535.0;
      while (code < 255 && v > (decoded[std::size_t(code)] + decoded[std::size_t(code) + 1]) / 2)
        ++code;
      table[std::size_t(i)] = std::uint8_t(code);
    }
  }
};

const SrgbEncoder& srgbEncoder() {
  static const SrgbEncoder encoder;
  return encoder;
}

std::uint8_t encodeLinear8(float v) {
  return std::uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}

}  // namespace

std::uint8_t encodeSrgb8(float linear) {
  const float v = std::clamp(linear, 0.0f, 1.0f);  // NaN becomes 0 below
  // v > 0: adding a half and truncating rounds to nearest, as the table was built for.
  const int index = v > 0 ? int(v * 65535.0f + 0.5f) : 0;  // NOLINT(bugprone-incorrect-roundings)
  return srgbEncoder().table[std::size_t(index)];
}

PreparedFrame prepareFrame(const core::Image& image, const std::string& stimulusId) {
  if (image.empty())
    throw core::Error("display.frame", fmt::format("stimulus '{}' has an empty frame", stimulusId));
  const int r = image.channelIndex("R"), g = image.channelIndex("G"), b = image.channelIndex("B");
  const int y = image.channelIndex("Y"), a = image.channelIndex("A");
  const bool rgb = r >= 0 && g >= 0 && b >= 0;
  if (!rgb && y < 0)
    throw core::Error(
        "display.frame",
        fmt::format("a frame of stimulus '{}' has neither R, G, B nor Y channels", stimulusId));
  PreparedFrame frame;
  frame.width = image.width();
  frame.height = image.height();
  const std::size_t n = image.pixelCount();
  frame.rgba.resize(n * 4);
  const float* planes[3] = {image.channel(rgb ? r : y).data(), image.channel(rgb ? g : y).data(),
                            image.channel(rgb ? b : y).data()};
  const float* alpha = a >= 0 ? image.channel(a).data() : nullptr;
  const auto& table = srgbEncoder().table;
  std::uint8_t* out = frame.rgba.data();
  for (std::size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      const float v = planes[c][i];
      // Written out rather than calling encodeSrgb8: this loop is the worker's whole job.
      // NOLINTNEXTLINE(bugprone-incorrect-roundings): v > 0, as in encodeSrgb8.
      const int index = v > 0 ? (v < 1 ? int(v * 65535.0f + 0.5f) : 65535) : 0;
      out[4 * i + std::size_t(c)] = table[std::size_t(index)];
    }
    out[4 * i + 3] = alpha ? encodeLinear8(alpha[i]) : 255;
  }
  return frame;
}

PreparedStimulus prepareStimulus(const LoadedStimulus& stimulus) {
  PreparedStimulus prepared;
  prepared.id = stimulus.id;
  prepared.fps = stimulus.fps;
  prepared.loop = stimulus.loop;
  if (stimulus.frames.empty())
    throw core::Error("display.frame", fmt::format("stimulus '{}' has no frames", stimulus.id));
  prepared.frames.reserve(stimulus.frames.size());
  for (const core::Image& image : stimulus.frames) {
    prepared.frames.push_back(prepareFrame(image, stimulus.id));
    const PreparedFrame& first = prepared.frames.front();
    if (prepared.frames.back().width != first.width ||
        prepared.frames.back().height != first.height)
      throw core::Error(
          "display.frame",
          fmt::format("stimulus '{}' mixes frame sizes ({}x{} and {}x{})", stimulus.id, first.width,
                      first.height, prepared.frames.back().width, prepared.frames.back().height));
  }
  return prepared;
}

std::future<PreparedStimulus> prepareStimulusAsync(std::shared_ptr<const LoadedStimulus> stimulus) {
  APPARATUS_CHECK(stimulus != nullptr);
  return std::async(std::launch::async, [stimulus] { return prepareStimulus(*stimulus); });
}

StimulusTextures uploadStimulus(const PreparedStimulus& prepared) {
  StimulusTextures textures;
  textures.id = prepared.id;
  textures.fps = prepared.fps;
  textures.loop = prepared.loop;
  if (!prepared.frames.empty()) {
    textures.width = prepared.frames.front().width;
    textures.height = prepared.frames.front().height;
  }
  textures.frames.reserve(prepared.frames.size());
  for (const PreparedFrame& frame : prepared.frames)
    textures.frames.push_back(GlTexture::srgba8(frame.width, frame.height, frame.rgba));
  return textures;
}

}  // namespace apparatus::experiments

namespace apparatus::experiments {

StimulusTextures TexturePool::upload(const PreparedStimulus& prepared) {
  StimulusTextures textures;
  textures.id = prepared.id;
  textures.fps = prepared.fps;
  textures.loop = prepared.loop;
  if (!prepared.frames.empty()) {
    textures.width = prepared.frames.front().width;
    textures.height = prepared.frames.front().height;
  }
  textures.frames.reserve(prepared.frames.size());
  for (const PreparedFrame& frame : prepared.frames) {
    auto& free = m_free[{frame.width, frame.height}];
    if (free.empty()) {
      textures.frames.push_back(GlTexture::srgba8(frame.width, frame.height, frame.rgba));
      continue;
    }
    GlTexture texture = std::move(free.back());
    free.pop_back();
    m_freeBytes -= frame.rgba.size();
    texture.update(frame.rgba);
    textures.frames.push_back(std::move(texture));
  }
  return textures;
}

void TexturePool::recycle(StimulusTextures&& textures) {
  for (GlTexture& texture : textures.frames) {
    const std::size_t bytes = std::size_t(texture.width()) * texture.height() * 4;
    if (texture.format() != TextureFormat::Srgb8A8 || m_freeBytes + bytes > m_maxFreeBytes)
      continue;
    m_freeBytes += bytes;
    m_free[{texture.width(), texture.height()}].push_back(std::move(texture));
  }
  textures.frames.clear();
}

}  // namespace apparatus::experiments
