// A bounds-checked scan of an OpenEXR file's header, run on the raw bytes before OpenEXR sees
// them.
//
// OpenEXR 3.1 allocates from header values before it checks them against anything: an opaque
// attribute of N bytes allocates N bytes, the line buffers are sized from the data window times
// the channel list, and a tiled file's offset table from the tile count (a 16384 x 16384 image
// in 1 x 1 tiles asks for 2 GiB from a file of a few hundred bytes). This scan reads the same
// header with plain integer arithmetic and refuses, with an Error naming the file, anything
// that would make OpenEXR allocate more than the file and the ImageLimits justify:
//   - a bad magic number                                          image.not-exr
//   - a version other than 2, unknown flags, an attribute that
//     runs past the end of the file, a malformed channel list,
//     a chunk offset table longer than the rest of the file       image.corrupt
//   - multi-part and deep files, subsampled channels              image.unsupported
//   - a size or channel count beyond the limits                   image.invalid-size,
//                                                                 image.too-large,
//                                                                 image.too-many-channels
// The file layout follows the OpenEXR file format document ("The Header", "Line Offset Table").
// Where an attribute appears twice the last one counts, as in OpenEXR's reader; a missing data
// window means OpenEXR's default 64 x 64.
#pragma once

#include "core/image.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace apparatus::core {

struct ExrHeaderScan {
  int version = 0;  // the whole version field (number and flags)
  bool tiled = false;
  std::int64_t width = 0, height = 0;
  std::vector<std::string> channels;  // in file order (OpenEXR sorts them by name)
  int compression = 0;
  std::uint32_t tileWidth = 0, tileHeight = 0;
  int levelMode = 0;       // 0 one level, 1 mipmap, 2 ripmap
  int roundingMode = 0;    // 0 down, 1 up
  std::int64_t chunks = 0;  // entries in the offset table
  std::size_t headerBytes = 0;  // magic, version and header, up to the offset table
};

// Throws Error (codes above) when the header must not reach OpenEXR.
ExrHeaderScan scanExrHeader(std::string_view bytes, const std::string& name,
                            const ImageLimits& limits);

}  // namespace apparatus::core
