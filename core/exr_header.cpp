#include "core/exr_header.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cstring>
#include <optional>

namespace apparatus::core {
namespace {

constexpr int kTiledFlag = 0x200, kLongNamesFlag = 0x400, kNonImageFlag = 0x800,
              kMultiPartFlag = 0x1000;

class Reader {
 public:
  Reader(std::string_view bytes, std::size_t pos, const std::string& name)
      : m_bytes(bytes), m_pos(pos), m_name(name) {}

  std::size_t pos() const { return m_pos; }
  std::size_t left() const { return m_bytes.size() - m_pos; }

  [[noreturn]] void corrupt(const std::string& what) const {
    throw Error("image.corrupt", fmt::format("corrupt OpenEXR header: {}", what), FileLoc{m_name});
  }

  // A NUL-terminated string of at most maxLength characters. OpenEXR reads such a string up to
  // the NUL or up to maxLength characters and then goes on *without* a NUL: a longer one would
  // make OpenEXR see another layout than this scan, so it is refused.
  std::string text(const char* what, std::size_t maxLength) {
    const std::size_t limit = std::min(left(), maxLength + 1);
    const void* nul = std::memchr(m_bytes.data() + m_pos, '\0', limit);
    if (!nul)
      corrupt(limit <= maxLength ? fmt::format("the file ends inside {}", what)
                                 : fmt::format("{} is longer than {} characters", what, maxLength));
    const std::size_t length =
        std::size_t(static_cast<const char*>(nul) - (m_bytes.data() + m_pos));
    std::string out(m_bytes.substr(m_pos, length));
    m_pos += length + 1;
    return out;
  }

  std::int32_t int32(const char* what) {
    if (left() < 4) corrupt(fmt::format("the file ends inside {}", what));
    const auto* b = reinterpret_cast<const unsigned char*>(m_bytes.data() + m_pos);
    m_pos += 4;
    return std::int32_t(std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 |
                        std::uint32_t(b[3]) << 24);
  }

  std::uint8_t byte(const char* what) {
    if (left() < 1) corrupt(fmt::format("the file ends inside {}", what));
    return std::uint8_t(m_bytes[m_pos++]);
  }

  void skip(std::size_t n) { m_pos += n; }

 private:
  std::string_view m_bytes;
  std::size_t m_pos;
  const std::string& m_name;
};

// The value size OpenEXR 3.1 reads for each attribute type of fixed size, whatever size the
// file declares (TypedAttribute::readValueFrom ignores it). 0: not a fixed-size type.
std::size_t fixedValueSize(const std::string& type) {
  static const std::pair<const char*, std::size_t> kSizes[] = {
      {"box2i", 16},  {"box2f", 16},       {"chromaticities", 32}, {"compression", 1},
      {"envmap", 1},  {"lineOrder", 1},    {"deepImageState", 1},  {"double", 8},
      {"float", 4},   {"int", 4},          {"keycode", 28},        {"m33d", 72},
      {"m33f", 36},   {"m44d", 128},       {"m44f", 64},           {"rational", 8},
      {"tiledesc", 9}, {"timecode", 8},    {"v2d", 16},            {"v2f", 8},
      {"v2i", 8},     {"v3d", 24},         {"v3f", 12},            {"v3i", 12}};
  for (const auto& [name, size] : kSizes)
    if (type == name) return size;
  return 0;
}

std::uint32_t readUint32(std::string_view v, std::size_t at) {
  const auto* b = reinterpret_cast<const unsigned char*>(v.data() + at);
  return std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 |
         std::uint32_t(b[3]) << 24;
}

// Variable-size values whose reader in OpenEXR 3.1 trusts counts inside the value: they must
// fill the declared size exactly, so that OpenEXR reads what this scan read and allocates no
// more than the file holds.
void checkVariableValue(const Reader& in, const std::string& attribute, const std::string& type,
                        std::string_view value) {
  if (type == "preview") {
    // width, height, then width x height RGBA bytes (PreviewImage allocates them first).
    if (value.size() < 8)
      in.corrupt(fmt::format("preview '{}' is shorter than 8 bytes", attribute));
    const std::uint64_t w = readUint32(value, 0), h = readUint32(value, 4);
    if (8 + w * h * 4 != value.size())
      in.corrupt(fmt::format("preview '{}' of {} x {} pixels does not fill its {} bytes", attribute,
                             w, h, value.size()));
  } else if (type == "stringvector") {
    std::size_t at = 0;
    while (at < value.size()) {
      if (value.size() - at < 4)
        in.corrupt(fmt::format("string list '{}' ends inside a length", attribute));
      const std::int32_t length = std::int32_t(readUint32(value, at));
      at += 4;
      if (length < 0 || std::size_t(length) > value.size() - at)
        in.corrupt(fmt::format("string list '{}' holds a string of {} bytes past its end",
                               attribute, length));
      at += std::size_t(length);
    }
  } else if (type == "floatvector") {
    if (value.size() % 4 != 0)
      in.corrupt(fmt::format("float list '{}' is {} bytes, not a multiple of 4", attribute,
                             value.size()));
  } else if (type == "idmanifest") {
    if (value.size() < 4)
      in.corrupt(fmt::format("ID manifest '{}' is shorter than 4 bytes", attribute));
  }
}

int linesPerChunk(int compression) {
  switch (compression) {
    case 0: case 1: case 2: return 1;     // none, RLE, ZIPS
    case 3: case 5: return 16;            // ZIP, PXR24
    case 4: case 6: case 7: case 8: return 32;  // PIZ, B44, B44A, DWAA
    case 9: return 256;                   // DWAB
    default: return 0;
  }
}

int floorLog2(std::int64_t x) {
  int y = 0;
  while (x > 1) {
    x >>= 1;
    ++y;
  }
  return y;
}

int ceilLog2(std::int64_t x) {
  int y = 0, r = 0;
  while (x > 1) {
    if (x & 1) r = 1;
    x >>= 1;
    ++y;
  }
  return y + r;
}

// The tile layout rules of the OpenEXR format (ImfTiledMisc): levels and tiles per level.
std::int64_t levelSize(std::int64_t size, int level, int rounding) {
  const std::int64_t b = std::int64_t(1) << level;
  std::int64_t s = size / b;
  if (rounding == 1 && s * b < size) ++s;
  return std::max<std::int64_t>(s, 1);
}

std::int64_t tilesAlong(std::int64_t size, std::uint32_t tile, int levels, int rounding) {
  std::int64_t total = 0;
  for (int l = 0; l < levels; ++l) total += (levelSize(size, l, rounding) + tile - 1) / tile;
  return total;
}

}  // namespace

ExrHeaderScan scanExrHeader(std::string_view bytes, const std::string& name,
                            const ImageLimits& limits) {
  if (bytes.size() < 4 || std::memcmp(bytes.data(), "\x76\x2f\x31\x01", 4) != 0)
    throw Error("image.not-exr", "not an OpenEXR file (bad magic number)", FileLoc{name});
  Reader in(bytes, 4, name);
  ExrHeaderScan scan;
  scan.version = in.int32("the version field");
  if ((scan.version & 0xff) != 2)
    in.corrupt(fmt::format("file format version {} (OpenEXR files are version 2)",
                           scan.version & 0xff));
  if (scan.version & kMultiPartFlag)
    throw Error("image.unsupported", "multi-part OpenEXR files are not supported", FileLoc{name},
                "save the image as a single-part file");
  if (scan.version & kNonImageFlag)
    throw Error("image.unsupported", "deep OpenEXR images are not supported", FileLoc{name},
                "flatten the deep image to a scanline or tiled one");
  if (scan.version & ~(0xff | kTiledFlag | kLongNamesFlag))
    in.corrupt(fmt::format("unknown flags 0x{:x} in the version field", scan.version & ~0xff));
  scan.tiled = scan.version & kTiledFlag;

  // OpenEXR reads every name (attribute, type, channel) up to 255 characters, flag or not.
  constexpr std::size_t maxName = 255;
  std::optional<std::string_view> channels, dataWindow, tiles;
  for (;;) {
    std::string attribute = in.text("an attribute name", maxName);
    if (attribute.empty()) break;
    std::string type = in.text("an attribute type", maxName);
    const std::int32_t size = in.int32("an attribute size");
    if (size < 0 || std::size_t(size) > in.left())
      in.corrupt(fmt::format("attribute '{}' claims {} bytes but {} remain in the file", attribute,
                             size, in.left()));
    const std::string_view value = bytes.substr(in.pos(), std::size_t(size));
    in.skip(std::size_t(size));
    const std::size_t fixed = fixedValueSize(type);
    if (fixed != 0 && value.size() != fixed)
      in.corrupt(fmt::format("attribute '{}' of type {} is {} bytes instead of {}", attribute, type,
                             value.size(), fixed));
    checkVariableValue(in, attribute, type, value);
    if (type == "chlist") {
      // Read up to its terminating empty name, the list must end exactly at its declared size.
      Reader list(value, 0, name);
      for (;;) {
        if (list.text("a channel name", maxName).empty()) break;
        list.skip(16);
        if (list.pos() > value.size())
          list.corrupt(fmt::format("channel list '{}' is cut short", attribute));
      }
      if (list.pos() != value.size())
        in.corrupt(fmt::format("channel list '{}' ends {} bytes before its declared size",
                               attribute, value.size() - list.pos()));
    }
    auto expect = [&](const char* wanted) {
      if (type != wanted)
        in.corrupt(
            fmt::format("attribute '{}' has type '{}' instead of '{}'", attribute, type, wanted));
    };
    if (attribute == "channels") {
      expect("chlist");
      channels = value;
    } else if (attribute == "dataWindow") {
      expect("box2i");
      dataWindow = value;
    } else if (attribute == "compression") {
      expect("compression");
      scan.compression = std::uint8_t(value[0]);
    } else if (attribute == "tiles") {
      expect("tiledesc");
      tiles = value;
    }
  }
  scan.headerBytes = in.pos();

  // The channel list: name, pixel type, pLinear, 3 reserved bytes, x and y sampling.
  if (channels) {
    Reader list(*channels, 0, name);
    for (;;) {
      std::string channel = list.text("a channel name", maxName);
      if (channel.empty()) break;
      const std::int32_t type = list.int32("a channel's pixel type");
      list.byte("a channel's pLinear flag");
      for (int i = 0; i < 3; ++i) list.byte("a channel's reserved bytes");
      const std::int32_t xSampling = list.int32("a channel's x sampling");
      const std::int32_t ySampling = list.int32("a channel's y sampling");
      if (type < 0 || type > 2)
        in.corrupt(fmt::format("channel '{}' has the unknown pixel type {}", channel, type));
      if (xSampling < 1 || ySampling < 1)
        in.corrupt(
            fmt::format("channel '{}' has the sampling {} x {}", channel, xSampling, ySampling));
      if (xSampling != 1 || ySampling != 1)
        throw Error("image.unsupported",
                    fmt::format("channel '{}' is subsampled; only full-resolution channels are "
                                "supported",
                                channel),
                    FileLoc{name});
      scan.channels.push_back(std::move(channel));
      if (std::int64_t(scan.channels.size()) > limits.maxChannels) break;
    }
  }

  std::int64_t xMin = 0, yMin = 0, xMax = 63, yMax = 63;  // OpenEXR's default header
  if (dataWindow) {
    Reader box(*dataWindow, 0, name);
    xMin = box.int32("the data window");
    yMin = box.int32("the data window");
    xMax = box.int32("the data window");
    yMax = box.int32("the data window");
  }
  // OpenEXR adds to these coordinates in int; keep them far from overflowing.
  constexpr std::int64_t kMaxCoordinate = std::int64_t(1) << 30;
  for (std::int64_t c : {xMin, yMin, xMax, yMax})
    if (c < -kMaxCoordinate || c > kMaxCoordinate)
      in.corrupt(fmt::format("the data window ({}, {}) - ({}, {}) lies beyond +-2^30", xMin, yMin,
                             xMax, yMax));
  scan.width = xMax - xMin + 1;
  scan.height = yMax - yMin + 1;
  limits.check(scan.width, scan.height, std::int64_t(scan.channels.size()), name);

  if (linesPerChunk(scan.compression) == 0)
    in.corrupt(fmt::format("unknown compression {}", scan.compression));
  if (scan.tiled) {
    if (!tiles) in.corrupt("a tiled file without a tile description");
    Reader t(*tiles, 0, name);
    scan.tileWidth = std::uint32_t(t.int32("the tile description"));
    scan.tileHeight = std::uint32_t(t.int32("the tile description"));
    const std::uint8_t mode = t.byte("the tile description");
    scan.levelMode = mode & 0x0f;
    scan.roundingMode = mode >> 4;
    if (scan.tileWidth == 0 || scan.tileHeight == 0 || scan.tileWidth > 0x7fffffffu ||
        scan.tileHeight > 0x7fffffffu)
      in.corrupt(fmt::format("tile size {} x {}", scan.tileWidth, scan.tileHeight));
    if (scan.levelMode > 2 || scan.roundingMode > 1)
      in.corrupt(fmt::format("unknown level mode 0x{:02x}", mode));
    auto log2 = scan.roundingMode == 0 ? floorLog2 : ceilLog2;
    switch (scan.levelMode) {
      case 0:
        scan.chunks = tilesAlong(scan.width, scan.tileWidth, 1, 0) *
                      tilesAlong(scan.height, scan.tileHeight, 1, 0);
        break;
      case 1: {
        const int levels = log2(std::max(scan.width, scan.height)) + 1;
        for (int l = 0; l < levels; ++l)
          scan.chunks +=
              tilesAlong(levelSize(scan.width, l, scan.roundingMode), scan.tileWidth, 1, 0) *
              tilesAlong(levelSize(scan.height, l, scan.roundingMode), scan.tileHeight, 1, 0);
        break;
      }
      default:
        scan.chunks =
            tilesAlong(scan.width, scan.tileWidth, log2(scan.width) + 1, scan.roundingMode) *
            tilesAlong(scan.height, scan.tileHeight, log2(scan.height) + 1, scan.roundingMode);
        break;
    }
  } else {
    const int lines = linesPerChunk(scan.compression);
    scan.chunks = (scan.height + lines - 1) / lines;
  }
  // Every chunk has an 8-byte entry in the offset table that follows the header.
  const std::size_t rest = bytes.size() - scan.headerBytes;
  if (scan.chunks > std::int64_t(rest / 8))
    throw Error("image.corrupt",
                fmt::format("truncated OpenEXR file: the header announces {} chunks, whose offset "
                            "table alone needs {} bytes, but only {} bytes follow the header",
                            scan.chunks, scan.chunks * 8, rest),
                FileLoc{name});
  return scan;
}

}  // namespace apparatus::core
