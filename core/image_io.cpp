#include "core/image_io.hpp"

#include "core/error.hpp"
#include "core/exr_io.hpp"
#include "core/file_io.hpp"
#include "core/png_io.hpp"

#include <cstring>

namespace apparatus::core {

ImageFormat detectImageFormat(std::string_view bytes) {
  if (bytes.size() >= 4 && std::memcmp(bytes.data(), "\x76\x2f\x31\x01", 4) == 0)
    return ImageFormat::Exr;
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), "\x89PNG\r\n\x1a\n", 8) == 0)
    return ImageFormat::Png;
  return ImageFormat::Unknown;
}

static constexpr std::size_t kMaxImageFileBytes = std::size_t(4) << 30;

Image readImage(const std::filesystem::path& path, bool linearizePng, const ImageLimits& limits) {
  std::string bytes = readFile(path, kMaxImageFileBytes);
  switch (detectImageFormat(bytes)) {
    case ImageFormat::Exr: return readExrMemory(bytes, path.string(), limits);
    case ImageFormat::Png: return readPngMemory(bytes, path.string(), {linearizePng}, limits);
    default:
      throw Error("image.unknown-format",
                  bytes.empty() ? "file is empty"
                                : "not an OpenEXR or PNG file (apparatus reads .exr and .png)",
                  FileLoc{path.string()});
  }
}

ImageInfo probeImage(const std::filesystem::path& path) {
  std::string bytes = readFile(path, kMaxImageFileBytes);
  switch (detectImageFormat(bytes)) {
    case ImageFormat::Exr: return probeExrMemory(bytes, path.string());
    case ImageFormat::Png: return probePngMemory(bytes, path.string());
    default:
      throw Error("image.unknown-format",
                  bytes.empty() ? "file is empty"
                                : "not an OpenEXR or PNG file (apparatus reads .exr and .png)",
                  FileLoc{path.string()});
  }
}

}  // namespace apparatus::core
