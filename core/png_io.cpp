#include "core/png_io.hpp"

#include "core/color.hpp"
#include "core/error.hpp"
#include "core/file_io.hpp"

#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

// libpng reports errors by longjmp. Every function below that calls into libpng after a
// setjmp keeps only plain data in its own frame, so the jump skips no destructor; buffers are
// owned by the caller.

namespace apparatus::core {
namespace {

struct PngError {
  char message[256] = "";
};

void onError(png_structp png, png_const_charp message) {
  auto* error = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(error->message, sizeof error->message, "%s", message);
  png_longjmp(png, 1);
}
void onWarning(png_structp, png_const_charp) {}

struct MemorySource {
  const unsigned char* data;
  std::size_t size;
  std::size_t pos;
};

void readFromMemory(png_structp png, png_bytep out, png_size_t count) {
  auto* src = static_cast<MemorySource*>(png_get_io_ptr(png));
  if (count > src->size - src->pos) png_error(png, "unexpected end of file");
  std::memcpy(out, src->data + src->pos, count);
  src->pos += count;
}

struct Header {
  png_uint_32 width = 0, height = 0;
  int bitDepth = 0, colorType = 0, interlace = 0, channels = 0;
  int originalBitDepth = 0, originalColorType = 0;
  std::size_t rowBytes = 0;
};

// Reads up to the pixels and sets the expansions we want. Plain data only (see top).
bool readHeader(png_structp png, png_infop info, MemorySource* src, Header* h, bool expand) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_read_fn(png, src, readFromMemory);
  // libpng's own width and height limits stay at its defaults (10^6): it sizes its row buffers
  // from the header before ImageLimits can be checked, and a 2^31-pixel row would ask for 16 GiB.
  // ImageLimits (16384 by default, checked next) is the tighter limit with the clearer message.
  png_set_user_limits(png, 1000000, 1000000);
  png_set_chunk_cache_max(png, 1000);
  png_set_chunk_malloc_max(png, 8u << 20);
  png_read_info(png, info);
  png_get_IHDR(png, info, &h->width, &h->height, &h->bitDepth, &h->colorType, &h->interlace,
               nullptr, nullptr);
  h->originalBitDepth = h->bitDepth;
  h->originalColorType = h->colorType;
  if (expand) {
    if (h->colorType == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
    if (h->colorType == PNG_COLOR_TYPE_GRAY && h->bitDepth < 8) png_set_expand_gray_1_2_4_to_8(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
    if (h->bitDepth == 16) png_set_swap(png);
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    h->bitDepth = png_get_bit_depth(png, info);
    h->colorType = png_get_color_type(png, info);
    h->channels = png_get_channels(png, info);
    h->rowBytes = png_get_rowbytes(png, info);
  }
  return true;
}

bool readRows(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, info);
  return true;
}

struct ReadContext {
  png_structp png = nullptr;
  png_infop info = nullptr;
  PngError error;
  ReadContext() {
    png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, onError, onWarning);
    if (png) info = png_create_info_struct(png);
  }
  ~ReadContext() { png_destroy_read_struct(&png, info ? &info : nullptr, nullptr); }
};

const char* colorTypeName(int type) {
  switch (type) {
    case PNG_COLOR_TYPE_GRAY: return "gray";
    case PNG_COLOR_TYPE_GRAY_ALPHA: return "gray+alpha";
    case PNG_COLOR_TYPE_RGB: return "rgb";
    case PNG_COLOR_TYPE_RGB_ALPHA: return "rgba";
    case PNG_COLOR_TYPE_PALETTE: return "palette";
    default: return "unknown";
  }
}

void checkSignature(std::string_view bytes, const std::string& name) {
  if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0)
    throw Error("image.not-png", "not a PNG file (bad signature)", FileLoc{name});
}

// Walks the chunk list on the raw bytes before libpng sees them. libpng 1.6 allocates a
// chunk's declared length before it reads the chunk (text chunks among others, whatever
// png_set_chunk_malloc_max says), so a few hundred bytes could ask for 2 GiB; every chunk up to
// IEND must fit in the file. A file that ends between chunks is left to libpng, which reports
// it as truncated.
void checkChunks(std::string_view bytes, const std::string& name) {
  std::size_t at = 8;
  while (bytes.size() - at >= 8) {
    const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + at);
    const std::uint64_t length = std::uint64_t(b[0]) << 24 | std::uint64_t(b[1]) << 16 |
                                 std::uint64_t(b[2]) << 8 | std::uint64_t(b[3]);
    std::string type;
    for (int i = 4; i < 8; ++i) type += (b[i] >= 0x20 && b[i] < 0x7f) ? char(b[i]) : '?';
    const std::uint64_t remaining = bytes.size() - at - 8;
    if (length + 4 > remaining)
      throw Error("image.corrupt",
                  fmt::format("truncated PNG file: chunk '{}' at byte {} claims {} bytes (and a "
                              "4-byte checksum) but only {} bytes follow its header",
                              type, at, length, remaining),
                  FileLoc{name});
    if (type == "IEND") return;
    at += 12 + std::size_t(length);
  }
}

void collectText(png_structp png, png_infop info, std::map<std::string, std::string>& out) {
  png_textp text = nullptr;
  int count = 0;
  png_get_text(png, info, &text, &count);
  for (int i = 0; i < count; ++i)
    out[text[i].key] =
        std::string(text[i].text ? text[i].text : "",
                    text[i].compression > 0 ? text[i].itxt_length : text[i].text_length);
}

// Checks a PNG's signature and chunks and reads its header into ctx, from src (which libpng
// reads from until ctx is done), expanded to 8 or 16 bits per channel or not.
Header startReading(std::string_view bytes, const std::string& name, ReadContext& ctx,
                    MemorySource& src, bool expand) {
  checkSignature(bytes, name);
  checkChunks(bytes, name);
  if (!ctx.info) throw Error("image.read", "libpng could not start", FileLoc{name});
  src = {reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), 0};
  Header h;
  if (!readHeader(ctx.png, ctx.info, &src, &h, expand))
    throw Error("image.corrupt", fmt::format("corrupt PNG file: {}", ctx.error.message),
                FileLoc{name});
  return h;
}

}  // namespace

ImageInfo probePngMemory(std::string_view bytes, const std::string& name) {
  ReadContext ctx;
  MemorySource src{};
  const Header h = startReading(bytes, name, ctx, src, false);
  ImageInfo info;
  info.format = "png";
  info.width = int(h.width);
  info.height = int(h.height);
  info.bitDepth = h.bitDepth;
  info.colorType = colorTypeName(h.colorType);
  info.compression = "deflate";
  const char* type = h.bitDepth == 16 ? "uint16" : "uint8";
  std::vector<std::string> names;
  switch (h.colorType) {
    case PNG_COLOR_TYPE_GRAY: names = {"Y"}; break;
    case PNG_COLOR_TYPE_GRAY_ALPHA: names = {"Y", "A"}; break;
    case PNG_COLOR_TYPE_RGB_ALPHA: names = {"R", "G", "B", "A"}; break;
    default: names = {"R", "G", "B"}; break;
  }
  for (auto& n : names) info.channels.push_back({n, type});
  collectText(ctx.png, ctx.info, info.attributes);
  return info;
}

Image readPngMemory(std::string_view bytes, const std::string& name, const PngReadOptions& options,
                    const ImageLimits& limits) {
  ReadContext ctx;
  MemorySource src{};
  const Header h = startReading(bytes, name, ctx, src, true);
  limits.check(h.width, h.height, h.channels, name);
  if (h.bitDepth != 8 && h.bitDepth != 16)
    throw Error("image.unsupported", fmt::format("unsupported PNG bit depth {}", h.bitDepth),
                FileLoc{name});

  std::vector<unsigned char> pixels(h.rowBytes * h.height);
  std::vector<png_bytep> rows(h.height);
  for (png_uint_32 y = 0; y < h.height; ++y) rows[y] = pixels.data() + y * h.rowBytes;
  if (!readRows(ctx.png, ctx.info, rows.data()))
    throw Error("image.corrupt",
                fmt::format("corrupt or truncated PNG file: {}", ctx.error.message), FileLoc{name});

  std::vector<std::string> names;
  switch (h.channels) {
    case 1: names = {"Y"}; break;
    case 2: names = {"Y", "A"}; break;
    case 3: names = {"R", "G", "B"}; break;
    default: names = {"R", "G", "B", "A"}; break;
  }
  Image image(int(h.width), int(h.height), names);
  const double scale = 1.0 / (h.bitDepth == 16 ? 65535.0 : 255.0);
  // One entry per code value: the sRGB curve costs a pow() per pixel otherwise.
  std::vector<float> linearOf;
  if (options.decodeSrgb) {
    linearOf.resize(h.bitDepth == 16 ? 65536 : 256);
    for (std::size_t code = 0; code < linearOf.size(); ++code)
      linearOf[code] = float(srgbToLinear(code * scale));
  }
  const bool hasAlpha = h.channels == 2 || h.channels == 4;
  for (int c = 0; c < h.channels; ++c) {
    auto plane = image.channel(c);
    const bool colour = !(hasAlpha && c == h.channels - 1);
    for (png_uint_32 y = 0; y < h.height; ++y) {
      const unsigned char* row = rows[y];
      for (png_uint_32 x = 0; x < h.width; ++x) {
        std::size_t i = std::size_t(x) * h.channels + c;
        unsigned code =
            h.bitDepth == 16 ? unsigned(reinterpret_cast<const std::uint16_t*>(row)[i]) : row[i];
        plane[std::size_t(y) * h.width + x] =
            colour && options.decodeSrgb ? linearOf[code] : float(code * scale);
      }
    }
  }
  collectText(ctx.png, ctx.info, image.attributes());
  return image;
}

Image readPng(const std::filesystem::path& path, const PngReadOptions& options,
              const ImageLimits& limits) {
  const std::size_t maxBytes = std::size_t(limits.maxPixels) * 8 + (std::size_t(1) << 20);
  std::string bytes = readFile(path, maxBytes);
  return readPngMemory(bytes, path.string(), options, limits);
}

namespace {

struct WriteContext {
  png_structp png = nullptr;
  png_infop info = nullptr;
  PngError error;
  WriteContext() {
    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, onError, onWarning);
    if (png) info = png_create_info_struct(png);
  }
  ~WriteContext() { png_destroy_write_struct(&png, info ? &info : nullptr); }
};

struct WriteJob {
  std::FILE* file;
  png_uint_32 width, height;
  int bitDepth, colorType;
  bool srgb;
  png_textp text;
  int textCount;
  png_bytepp rows;
};

bool writeAll(png_structp png, png_infop info, const WriteJob* job) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, job->file);
  png_set_IHDR(png, info, job->width, job->height, job->bitDepth, job->colorType,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (job->srgb) png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  if (job->textCount > 0) png_set_text(png, info, job->text, job->textCount);
  // zlib level 2 with the Average filter on every row, not libpng's level 6 with each row's
  // filter chosen among five: a 512 x 512 stimulus frame encodes in 0.011 CPU-s instead of
  // 0.045 and comes out 118 KB instead of 95 KB. The hazy-gloss set writes 1200 such frames
  // (and their masks): the default's compression took about 40 of its 2,460 CPU-s; the PNGs
  // are about 4.4 % of the set's bytes (3.6 % before), the EXR files the bulk.
  png_set_compression_level(png, 2);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_AVG);
  png_write_info(png, info);
  if (job->bitDepth == 16) png_set_swap(png);
  png_write_image(png, job->rows);
  png_write_end(png, info);
  return true;
}

}  // namespace

void writePng(const std::filesystem::path& path, const Image& image,
              const PngWriteOptions& options) {
  APPARATUS_CHECK(options.bitDepth == 8 || options.bitDepth == 16);
  APPARATUS_CHECK(!image.empty());
  std::vector<int> sources;
  int colorType;
  const bool alpha = options.includeAlpha && image.hasChannel("A");
  if (image.hasChannel("R") && image.hasChannel("G") && image.hasChannel("B")) {
    sources = {image.channelIndex("R"), image.channelIndex("G"), image.channelIndex("B")};
    colorType = alpha ? PNG_COLOR_TYPE_RGB_ALPHA : PNG_COLOR_TYPE_RGB;
  } else if (image.hasChannel("Y") || image.channelCount() == 1) {
    sources = {image.hasChannel("Y") ? image.channelIndex("Y") : 0};
    colorType = alpha ? PNG_COLOR_TYPE_GRAY_ALPHA : PNG_COLOR_TYPE_GRAY;
  } else {
    detail::checkFailed(__FILE__, __LINE__, "writePng needs R,G,B or Y channels");
  }
  const int colourChannels = int(sources.size());
  if (alpha) sources.push_back(image.channelIndex("A"));

  const int n = int(sources.size());
  const std::size_t bytesPerSample = options.bitDepth / 8;
  const std::size_t rowBytes = std::size_t(image.width()) * n * bytesPerSample;
  std::vector<unsigned char> pixels(rowBytes * image.height());
  const double maxCode = options.bitDepth == 16 ? 65535.0 : 255.0;
  for (int y = 0; y < image.height(); ++y) {
    unsigned char* row = pixels.data() + y * rowBytes;
    for (int x = 0; x < image.width(); ++x) {
      for (int c = 0; c < n; ++c) {
        double v = image.at(sources[c], x, y);
        if (!std::isfinite(v)) v = 0;
        if (c < colourChannels && options.encodeSrgb) v = linearToSrgb(std::max(v, 0.0));
        double code = std::round(std::clamp(v, 0.0, 1.0) * maxCode);
        std::size_t i = std::size_t(x) * n + c;
        if (options.bitDepth == 16) reinterpret_cast<std::uint16_t*>(row)[i] = std::uint16_t(code);
        else row[i] = static_cast<unsigned char>(code);
      }
    }
  }
  std::vector<png_bytep> rows(image.height());
  for (int y = 0; y < image.height(); ++y) rows[y] = pixels.data() + y * rowBytes;

  // Attribute keys must be 1-79 Latin-1 characters; values are stored as UTF-8 iTXt.
  std::vector<std::string> keys;
  for (const auto& [key, value] : image.attributes()) keys.push_back(key.substr(0, 79));
  std::vector<png_text> text(keys.size());
  std::size_t i = 0;
  for (const auto& [key, value] : image.attributes()) {
    text[i].compression = PNG_ITXT_COMPRESSION_NONE;
    text[i].key = keys[i].data();
    text[i].text = const_cast<char*>(value.c_str());
    text[i].itxt_length = value.size();
    text[i].lang = nullptr;
    text[i].lang_key = nullptr;
    ++i;
  }

  AtomicFile out(path);
  std::FILE* file = std::fopen(out.path().c_str(), "wb");
  if (!file) failWrite(path, errno);
  WriteContext ctx;
  WriteJob job{file,
               png_uint_32(image.width()),
               png_uint_32(image.height()),
               options.bitDepth,
               colorType,
               options.encodeSrgb || options.tagSrgb,
               text.data(),
               int(text.size()),
               rows.data()};
  errno = 0;
  bool ok = ctx.info && writeAll(ctx.png, ctx.info, &job);
  int writeErrno = ok ? 0 : errno;
  if (std::fflush(file) != 0 && writeErrno == 0) writeErrno = errno ? errno : EIO;
  if (std::fclose(file) != 0 && writeErrno == 0) writeErrno = errno ? errno : EIO;
  if (writeErrno != 0) failWrite(path, writeErrno);
  if (!ok)
    throw Error("file.write", fmt::format("cannot write PNG file: {}", ctx.error.message),
                FileLoc{path.string()});
  out.commit();
}

}  // namespace apparatus::core
