#include "core/image.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>

namespace apparatus::core {

void ImageLimits::check(std::int64_t width, std::int64_t height, std::int64_t channels,
                        const std::filesystem::path& file) const {
  if (width <= 0 || height <= 0)
    failFile(file, "image.invalid-size", "image has an invalid size {} x {}", width, height);
  if (width > maxWidth || height > maxHeight || width * height > maxPixels)
    throw Error("image.too-large",
                fmt::format("image is {} x {} pixels, more than the limit of {} x {} ({} pixels)",
                            width, height, maxWidth, maxHeight, maxPixels),
                FileLoc{file.string()});
  if (channels <= 0 || channels > maxChannels)
    failFile(file, "image.too-many-channels", "image has {} channels; the limit is {}", channels,
             maxChannels);
  if (width * height * channels > maxSamples)
    throw Error("image.too-large",
                fmt::format("image is {} x {} pixels with {} channels, {} values in all, more "
                            "than the limit of {}",
                            width, height, channels, width * height * channels, maxSamples),
                FileLoc{file.string()});
}

Image::Image(int width, int height, std::vector<std::string> channels, float fill)
    : m_width(width), m_height(height), m_names(std::move(channels)) {
  APPARATUS_CHECK_GE(width, 0);
  APPARATUS_CHECK_GE(height, 0);
  m_planes.assign(m_names.size(), std::vector<float>(pixelCount(), fill));
}

int Image::channelIndex(std::string_view name) const {
  for (std::size_t i = 0; i < m_names.size(); ++i)
    if (m_names[i] == name) return int(i);
  return -1;
}

int Image::addChannel(const std::string& name, float fill) {
  if (int i = channelIndex(name); i >= 0) return i;
  m_names.push_back(name);
  m_planes.emplace_back(pixelCount(), fill);
  return int(m_names.size()) - 1;
}

void Image::removeChannel(std::string_view name) {
  int i = channelIndex(name);
  if (i < 0) return;
  m_names.erase(m_names.begin() + i);
  m_planes.erase(m_planes.begin() + i);
}

std::span<float> Image::channel(std::string_view name) {
  int i = channelIndex(name);
  if (i < 0) detail::checkFailed(__FILE__, __LINE__, fmt::format("no channel '{}'", name));
  return m_planes[i];
}

std::span<const float> Image::channel(std::string_view name) const {
  int i = channelIndex(name);
  if (i < 0) detail::checkFailed(__FILE__, __LINE__, fmt::format("no channel '{}'", name));
  return m_planes[i];
}

std::span<float> Image::channel(int index) {
  APPARATUS_CHECK(index >= 0 && index < channelCount());
  return m_planes[index];
}

std::span<const float> Image::channel(int index) const {
  APPARATUS_CHECK(index >= 0 && index < channelCount());
  return m_planes[index];
}

PlaneView<float> Image::plane(std::string_view name) {
  return {channel(name).data(), m_width, m_height};
}

PlaneView<const float> Image::plane(std::string_view name) const {
  return {channel(name).data(), m_width, m_height};
}

Image Image::selectChannels(const std::vector<std::string>& names) const {
  Image out(m_width, m_height, names);
  for (std::size_t i = 0; i < names.size(); ++i) {
    auto src = channel(names[i]);
    std::copy(src.begin(), src.end(), out.m_planes[i].begin());
  }
  out.m_attributes = m_attributes;
  return out;
}

Image Image::crop(int x0, int y0, int w, int h) const {
  int xa = std::clamp(x0, 0, m_width), ya = std::clamp(y0, 0, m_height);
  int xb = std::clamp(x0 + w, 0, m_width), yb = std::clamp(y0 + h, 0, m_height);
  Image out(xb - xa, yb - ya, m_names);
  for (std::size_t c = 0; c < m_names.size(); ++c)
    for (int y = ya; y < yb; ++y)
      std::copy_n(&m_planes[c][std::size_t(y) * m_width + xa], xb - xa,
                  &out.m_planes[c][std::size_t(y - ya) * out.m_width]);
  out.m_attributes = m_attributes;
  return out;
}

Image Image::resized(int newWidth, int newHeight) const {
  APPARATUS_CHECK(newWidth > 0 && newHeight > 0);
  Image out(newWidth, newHeight, m_names);
  out.m_attributes = m_attributes;
  // Each output pixel averages the source area it covers, weighting partial source pixels by
  // their overlap. For integer reduction factors this is an exact box filter; for enlargement
  // it degenerates to nearest-neighbour-like replication of the covering pixel.
  const double sx = double(m_width) / newWidth, sy = double(m_height) / newHeight;
  for (int oy = 0; oy < newHeight; ++oy) {
    double y0 = oy * sy, y1 = (oy + 1) * sy;
    for (int ox = 0; ox < newWidth; ++ox) {
      double x0 = ox * sx, x1 = (ox + 1) * sx;
      for (std::size_t c = 0; c < m_names.size(); ++c) {
        double sum = 0, weight = 0;
        for (int y = int(y0); y < std::min(m_height, int(std::ceil(y1))); ++y) {
          double wy = std::min(y1, y + 1.0) - std::max(y0, double(y));
          if (wy <= 0) continue;
          for (int x = int(x0); x < std::min(m_width, int(std::ceil(x1))); ++x) {
            double wx = std::min(x1, x + 1.0) - std::max(x0, double(x));
            if (wx <= 0) continue;
            sum += wx * wy * m_planes[c][std::size_t(y) * m_width + x];
            weight += wx * wy;
          }
        }
        out.m_planes[c][std::size_t(oy) * newWidth + ox] = float(weight > 0 ? sum / weight : 0);
      }
    }
  }
  return out;
}

}  // namespace apparatus::core
