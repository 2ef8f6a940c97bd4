// Image: width x height with named float channels, stored planar and row-major.
//
// Channel names follow OpenEXR conventions: "R", "G", "B", "A" for the beauty image,
// "Y" for gray, and "layer.R" style names for AOVs and layers ("N.x", "Z", "halo.R", ...).
// Each channel is one contiguous plane of width*height floats, so a channel can be handed
// to a filter as a span, and moving an Image moves pointers only.
// String attributes travel with the image into EXR headers and PNG text chunks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace apparatus::core {

// Sizes an image reader accepts, checked before any pixel memory is allocated.
struct ImageLimits {
  int maxWidth = 16384;
  int maxHeight = 16384;
  std::int64_t maxPixels = std::int64_t(16384) * 16384;
  int maxChannels = 64;
  // Values in all channels together (4 bytes each): a full-size RGBA image, not 64 channels of it.
  std::int64_t maxSamples = std::int64_t(1) << 30;

  // Throws Error("image.too-large") naming the file when width x height x channels is out of
  // bounds or not positive (also when width x height x channels exceeds maxSamples).
  void check(std::int64_t width, std::int64_t height, std::int64_t channels,
             const std::filesystem::path& file) const;
};

// A read-only or mutable 2D view of one channel.
template <typename T>
struct PlaneView {
  T* data = nullptr;
  int width = 0;
  int height = 0;

  T& operator()(int x, int y) const { return data[std::size_t(y) * width + x]; }
  std::span<T> span() const { return {data, std::size_t(width) * height}; }
};

class Image {
 public:
  Image() = default;
  Image(int width, int height, std::vector<std::string> channels = {"R", "G", "B", "A"},
        float fill = 0.0f);

  int width() const { return m_width; }
  int height() const { return m_height; }
  std::size_t pixelCount() const { return std::size_t(m_width) * m_height; }
  bool empty() const { return pixelCount() == 0; }

  const std::vector<std::string>& channelNames() const { return m_names; }
  int channelCount() const { return int(m_names.size()); }
  // Index of a channel, or -1 when absent.
  int channelIndex(std::string_view name) const;
  bool hasChannel(std::string_view name) const { return channelIndex(name) >= 0; }
  // Adds a channel filled with `fill`; returns its index. An existing channel is kept as is.
  int addChannel(const std::string& name, float fill = 0.0f);
  void removeChannel(std::string_view name);

  // Channel access; asking for a channel that is absent is a bug (InternalError).
  std::span<float> channel(std::string_view name);
  std::span<const float> channel(std::string_view name) const;
  std::span<float> channel(int index);
  std::span<const float> channel(int index) const;
  PlaneView<float> plane(std::string_view name);
  PlaneView<const float> plane(std::string_view name) const;

  float& at(int channel, int x, int y) { return m_planes[channel][std::size_t(y) * m_width + x]; }
  float at(int channel, int x, int y) const {
    return m_planes[channel][std::size_t(y) * m_width + x];
  }

  // Metadata carried into file headers (stimulus id, protocol hash, parameters as JSON).
  std::map<std::string, std::string>& attributes() { return m_attributes; }
  const std::map<std::string, std::string>& attributes() const { return m_attributes; }

  // A new image with the named channels only, in that order (all must exist).
  Image selectChannels(const std::vector<std::string>& names) const;
  // The rectangle [x0, x0+w) x [y0, y0+h), clipped to the image.
  Image crop(int x0, int y0, int w, int h) const;
  // Area-averaging resize (exact box filter for integer factors, bilinear-weighted otherwise).
  Image resized(int newWidth, int newHeight) const;

 private:
  int m_width = 0;
  int m_height = 0;
  std::vector<std::string> m_names;
  std::vector<std::vector<float>> m_planes;
  std::map<std::string, std::string> m_attributes;
};

}  // namespace apparatus::core
