// OpenEXR reading and writing: every channel, half or float, plus string attributes.
//
// Readers scan the raw header first (core/exr_header.hpp: attribute sizes, channel list, data
// window, chunk table, against ImageLimits and the file's length), so OpenEXR allocates nothing
// a hostile header asked for; they turn every OpenEXR exception into Error("image.corrupt")
// naming the file. OpenEXR's own global limits (Header::setMaxImageSize, setMaxTileSize) are set
// as well, because OpenEXR 3.1.5 has known problems with hostile headers.
#pragma once

#include "core/image.hpp"
#include "core/image_info.hpp"

#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <string_view>

namespace apparatus::core {

enum class ExrPixelType { Half, Float };

struct ExrWriteOptions {
  ExrPixelType pixelType = ExrPixelType::Float;
  // Channels always stored as 32-bit float whatever pixelType says (depth needs the precision).
  std::set<std::string> floatChannels = {"Z"};
};

Image readExr(const std::filesystem::path& path, const ImageLimits& limits = {});
// Parses EXR bytes held in memory; `name` is used in error messages.
Image readExrMemory(std::string_view bytes, const std::string& name,
                    const ImageLimits& limits = {});
// Header only: size, channels with their pixel types, compression, string attributes.
ImageInfo probeExrMemory(std::string_view bytes, const std::string& name);
// Written atomically (temporary file + rename). Attributes become EXR string attributes.
void writeExr(const std::filesystem::path& path, const Image& image,
              const ExrWriteOptions& options = {});
// A copy of the EXR file `source` at `target` (written atomically) whose header has these
// string attributes set as well; the pixels' compressed chunks are copied, not encoded again,
// so the file is what writeExr gives for the same pixels and attributes at a fraction of the cost.
void copyExrWithAttributes(const std::filesystem::path& source, const std::filesystem::path& target,
                           const std::map<std::string, std::string>& attributes);

}  // namespace apparatus::core
