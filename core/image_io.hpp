// Format-independent image reading and inspection (dispatch on the file's magic number).
#pragma once

#include "core/image.hpp"
#include "core/image_info.hpp"

#include <filesystem>

namespace apparatus::core {

// EXR or PNG. PNG values are decoded to linear when `linearizePng` (colour channels only).
Image readImage(const std::filesystem::path& path, bool linearizePng = true,
                const ImageLimits& limits = {});
// Header information only; throws Error("image.unknown-format") for anything else.
ImageInfo probeImage(const std::filesystem::path& path);

}  // namespace apparatus::core
