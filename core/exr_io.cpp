#include "core/exr_io.hpp"

#include "core/error.hpp"
#include "core/exr_header.hpp"
#include "core/file_io.hpp"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfStringAttribute.h>

#include <Iex.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <mutex>
#include <vector>

namespace apparatus::core {
namespace {

// An OpenEXR input stream over bytes already in memory (so the file is read once, with a
// size limit, and fuzzers can feed bytes directly).
class MemoryIStream : public Imf::IStream {
 public:
  MemoryIStream(std::string_view bytes, const std::string& name)
      : Imf::IStream(name.c_str()), m_bytes(bytes) {}

  bool read(char c[], int n) override {
    if (n < 0 || std::uint64_t(n) > m_bytes.size() - m_pos)
      throw Iex::InputExc("unexpected end of file");
    std::memcpy(c, m_bytes.data() + m_pos, std::size_t(n));
    m_pos += std::uint64_t(n);
    return m_pos < m_bytes.size();
  }
  std::uint64_t tellg() override { return m_pos; }
  void seekg(std::uint64_t pos) override {
    if (pos > m_bytes.size()) throw Iex::InputExc("seek past end of file");
    m_pos = pos;
  }

 private:
  std::string_view m_bytes;
  std::uint64_t m_pos = 0;
};

void setOpenExrLimits(const ImageLimits& limits) {
  static std::mutex mutex;
  std::lock_guard lock(mutex);
  // OpenEXR's own limit is a safety net behind ours: never tighter than the defaults, so
  // that our check (with its clearer message) is the one that refuses an oversized image.
  const ImageLimits defaults;
  Imf::Header::setMaxImageSize(std::max(limits.maxWidth, defaults.maxWidth),
                               std::max(limits.maxHeight, defaults.maxHeight));
  Imf::Header::setMaxTileSize(std::min(limits.maxWidth, 8192), std::min(limits.maxHeight, 8192));
}

// Attributes OpenEXR writes itself; everything else of string type is user metadata.
bool isStandardAttribute(std::string_view name) {
  static const char* kStandard[] = {"channels", "compression", "dataWindow", "displayWindow",
                                    "lineOrder", "pixelAspectRatio", "screenWindowCenter",
                                    "screenWindowWidth", "tiles", "type", "name", "version",
                                    "chunkCount"};
  for (const char* s : kStandard)
    if (name == s) return true;
  return false;
}

}  // namespace

Image readExrMemory(std::string_view bytes, const std::string& name, const ImageLimits& limits) {
  // Sizes, channels and tables are checked on the raw header before OpenEXR allocates anything.
  scanExrHeader(bytes, name, limits);
  setOpenExrLimits(limits);
  try {
    MemoryIStream stream(bytes, name);
    Imf::InputFile file(stream);
    const Imf::Header& header = file.header();
    if (header.hasType() && header.type() != Imf::SCANLINEIMAGE && header.type() != Imf::TILEDIMAGE)
      throw Error("image.unsupported", "deep or multi-part OpenEXR images are not supported",
                  FileLoc{name});
    const Imath::Box2i window = header.dataWindow();
    const std::int64_t width = std::int64_t(window.max.x) - window.min.x + 1;
    const std::int64_t height = std::int64_t(window.max.y) - window.min.y + 1;
    std::vector<std::string> names;
    std::int64_t channelCount = 0;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
      if (++channelCount > limits.maxChannels) break;
      if (it.channel().xSampling != 1 || it.channel().ySampling != 1)
        throw Error("image.unsupported",
                    fmt::format("channel '{}' is subsampled; only full-resolution channels are "
                                "supported", it.name()),
                    FileLoc{name});
      names.emplace_back(it.name());
    }
    limits.check(width, height, channelCount, name);

    Image image(int(width), int(height), names);
    Imf::FrameBuffer frameBuffer;
    for (std::size_t c = 0; c < names.size(); ++c) {
      auto plane = image.channel(int(c));
      frameBuffer.insert(names[c], Imf::Slice::Make(Imf::FLOAT, plane.data(), window, sizeof(float),
                                                    sizeof(float) * std::size_t(width)));
    }
    file.setFrameBuffer(frameBuffer);
    file.readPixels(window.min.y, window.max.y);

    for (auto it = header.begin(); it != header.end(); ++it) {
      if (isStandardAttribute(it.name())) continue;
      if (auto* text = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
        image.attributes()[it.name()] = text->value();
    }
    return image;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error("image.corrupt", fmt::format("corrupt or truncated OpenEXR file: {}", e.what()),
                FileLoc{name});
  }
}

ImageInfo probeExrMemory(std::string_view bytes, const std::string& name) {
  scanExrHeader(bytes, name, ImageLimits{});
  setOpenExrLimits(ImageLimits{});
  try {
    MemoryIStream stream(bytes, name);
    Imf::InputFile file(stream);
    const Imf::Header& header = file.header();
    ImageInfo info;
    info.format = "exr";
    const Imath::Box2i window = header.dataWindow();
    info.width = window.max.x - window.min.x + 1;
    info.height = window.max.y - window.min.y + 1;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
      const char* type = it.channel().type == Imf::HALF ? "half"
                         : it.channel().type == Imf::FLOAT ? "float" : "uint";
      info.channels.push_back({it.name(), type});
      info.bitDepth = std::max(info.bitDepth, it.channel().type == Imf::HALF ? 16 : 32);
    }
    static const char* kCompression[] = {"none", "rle", "zips", "zip", "piz", "pxr24",
                                         "b44", "b44a", "dwaa", "dwab"};
    int c = int(header.compression());
    info.compression = c >= 0 && c < 10 ? kCompression[c] : "unknown";
    for (auto it = header.begin(); it != header.end(); ++it) {
      if (isStandardAttribute(it.name())) continue;
      if (auto* text = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
        info.attributes[it.name()] = text->value();
    }
    return info;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error("image.corrupt", fmt::format("corrupt or truncated OpenEXR file: {}", e.what()),
                FileLoc{name});
  }
}

Image readExr(const std::filesystem::path& path, const ImageLimits& limits) {
  // A generous byte limit: the largest allowed float image with a few channels.
  const std::size_t maxBytes = std::size_t(limits.maxPixels) * 4 * 8 + (std::size_t(1) << 20);
  std::string bytes = readFile(path, maxBytes);
  return readExrMemory(bytes, path.string(), limits);
}

namespace {

// Runs write(temporary path) and renames the file into place; OpenEXR's exceptions become an
// Error naming `path` (a full disk or a read-only folder by its errno).
template <typename Write>
void writeAtomically(const std::filesystem::path& path, Write&& write) {
  AtomicFile out(path);
  try {
    write(out.path());
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    int saved = errno;
    if (saved == ENOSPC || saved == EDQUOT || saved == EFBIG || saved == EACCES || saved == EROFS)
      failWrite(path, saved);
    throw Error("file.write", fmt::format("cannot write OpenEXR file: {}", e.what()),
                FileLoc{path.string()});
  }
  out.commit();
}

}  // namespace

void copyExrWithAttributes(const std::filesystem::path& source, const std::filesystem::path& target,
                           const std::map<std::string, std::string>& attributes) {
  const ImageLimits limits;
  std::string bytes =
      readFile(source, std::size_t(limits.maxPixels) * 4 * 8 + (std::size_t(1) << 20));
  scanExrHeader(bytes, source.string(), limits);
  writeAtomically(target, [&](const std::filesystem::path& temp) {
    MemoryIStream stream(bytes, source.string());
    Imf::InputFile in(stream);
    Imf::Header header = in.header();
    for (const auto& [key, value] : attributes)
      if (!isStandardAttribute(key)) header.insert(key, Imf::StringAttribute(value));
    Imf::OutputFile file(temp.c_str(), header);
    file.copyPixels(in);
  });
}

void writeExr(const std::filesystem::path& path, const Image& image,
              const ExrWriteOptions& options) {
  APPARATUS_CHECK(!image.empty());
  writeAtomically(path, [&](const std::filesystem::path& temp) {
    Imf::Header header(image.width(), image.height());
    header.compression() = Imf::ZIP_COMPRESSION;
    for (const auto& [key, value] : image.attributes())
      if (!isStandardAttribute(key)) header.insert(key, Imf::StringAttribute(value));

    // Halves are converted from our floats before handing them to OpenEXR.
    std::vector<std::vector<Imath::half>> halves;
    Imf::FrameBuffer frameBuffer;
    for (int c = 0; c < image.channelCount(); ++c) {
      const std::string& name = image.channelNames()[c];
      bool asFloat = options.pixelType == ExrPixelType::Float || options.floatChannels.count(name);
      auto plane = image.channel(c);
      if (asFloat) {
        header.channels().insert(name, Imf::Channel(Imf::FLOAT));
        frameBuffer.insert(name, Imf::Slice(Imf::FLOAT, (char*)plane.data(), sizeof(float),
                                            sizeof(float) * std::size_t(image.width())));
      } else {
        header.channels().insert(name, Imf::Channel(Imf::HALF));
        auto& h = halves.emplace_back(plane.begin(), plane.end());
        frameBuffer.insert(name, Imf::Slice(Imf::HALF, (char*)h.data(), sizeof(Imath::half),
                                            sizeof(Imath::half) * std::size_t(image.width())));
      }
    }
    Imf::OutputFile file(temp.c_str(), header);
    file.setFrameBuffer(frameBuffer);
    file.writePixels(image.height());
  });
}

}  // namespace apparatus::core
