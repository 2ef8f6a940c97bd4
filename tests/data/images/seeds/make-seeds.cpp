// Regenerates the small valid images in this folder (they are committed; this documents them).
//
// They seed the EXR and PNG fuzz targets (bench/fuzz) with one file per feature the readers
// meet in practice: every OpenEXR compression, half/float/uint channels, tiled, mipmapped and
// ripmapped files, a shifted data window, decreasing line order, string attributes, and the
// kinds apparatus refuses (multi-part, deep, subsampled); every PNG colour type and bit depth,
// palettes with transparency, Adam7 interlacing and the three text chunk kinds.
// tests/hardening/image_inputs_test.cpp reads each one and checks what it must give.
//
// Build and run from this folder:
//   g++ -std=c++17 -O1 make-seeds.cpp -o /tmp/make-seeds \
//       $(pkg-config --cflags --libs OpenEXR libpng) && /tmp/make-seeds
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineOutputFile.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfMultiPartOutputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfOutputPart.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfTiledOutputFile.h>
#include <png.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using Imath::half;

// A smooth test pattern with a value per channel.
float pattern(int x, int y, int c) {
  return 0.1f + 0.8f * float((x * 7 + y * 13 + c * 29) % 37) / 36.0f;
}

struct Planes {
  std::vector<std::vector<half>> halves;
  std::vector<std::vector<float>> floats;
  std::vector<std::vector<unsigned>> uints;
};

// Fills a frame buffer for `names` with one pixel type per channel over `window`.
Imf::FrameBuffer frameBuffer(const Imath::Box2i& window, const std::vector<std::string>& names,
                             const std::vector<Imf::PixelType>& types, Planes& planes) {
  const int w = window.max.x - window.min.x + 1, h = window.max.y - window.min.y + 1;
  Imf::FrameBuffer fb;
  for (std::size_t c = 0; c < names.size(); ++c) {
    char* base = nullptr;
    std::size_t size = 0;
    if (types[c] == Imf::HALF) {
      auto& p = planes.halves.emplace_back(std::size_t(w) * h);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) p[std::size_t(y) * w + x] = pattern(x, y, int(c));
      base = reinterpret_cast<char*>(p.data());
      size = sizeof(half);
    } else if (types[c] == Imf::FLOAT) {
      auto& p = planes.floats.emplace_back(std::size_t(w) * h);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) p[std::size_t(y) * w + x] = pattern(x, y, int(c));
      base = reinterpret_cast<char*>(p.data());
      size = sizeof(float);
    } else {
      auto& p = planes.uints.emplace_back(std::size_t(w) * h);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) p[std::size_t(y) * w + x] = unsigned(x + y * w);
      base = reinterpret_cast<char*>(p.data());
      size = sizeof(unsigned);
    }
    base -= (std::ptrdiff_t(window.min.y) * w + window.min.x) * std::ptrdiff_t(size);
    fb.insert(names[c], Imf::Slice(types[c], base, size, size * std::size_t(w)));
  }
  return fb;
}

void scanline(const char* file, int w, int h, Imf::Compression compression,
              std::vector<std::string> names, std::vector<Imf::PixelType> types,
              Imath::V2i origin = {0, 0}, Imf::LineOrder order = Imf::INCREASING_Y,
              bool attributes = false) {
  Imath::Box2i window(origin, origin + Imath::V2i(w - 1, h - 1));
  Imf::Header header(window, window);
  header.compression() = compression;
  header.lineOrder() = order;
  for (std::size_t c = 0; c < names.size(); ++c)
    header.channels().insert(names[c], Imf::Channel(types[c]));
  if (attributes) {
    header.insert("apparatus:stimulus", Imf::StringAttribute("hazy-gloss-0001"));
    header.insert("apparatus:params", Imf::StringAttribute("{\"alpha_w\": 0.1125}"));
  }
  Planes planes;
  Imf::OutputFile out(file, header);
  out.setFrameBuffer(frameBuffer(window, names, types, planes));
  out.writePixels(h);
}

void tiled(const char* file, int w, int h, Imf::LevelMode mode, Imf::Compression compression) {
  Imf::Header header(w, h);
  header.compression() = compression;
  header.channels().insert("R", Imf::Channel(Imf::HALF));
  header.channels().insert("G", Imf::Channel(Imf::HALF));
  header.channels().insert("B", Imf::Channel(Imf::HALF));
  header.setTileDescription(Imf::TileDescription(8, 8, mode));
  Imf::TiledOutputFile out(file, header);
  for (int ly = 0; ly < out.numYLevels(); ++ly)
    for (int lx = 0; lx < out.numXLevels(); ++lx) {
      if (mode == Imf::MIPMAP_LEVELS && lx != ly) continue;
      const Imath::Box2i window = out.dataWindowForLevel(lx, ly);
      Planes planes;
      out.setFrameBuffer(
          frameBuffer(window, {"R", "G", "B"}, {Imf::HALF, Imf::HALF, Imf::HALF}, planes));
      out.writeTiles(0, out.numXTiles(lx) - 1, 0, out.numYTiles(ly) - 1, lx, ly);
    }
}

void multiPart(const char* file) {
  std::vector<Imf::Header> headers(2, Imf::Header(8, 8));
  for (int p = 0; p < 2; ++p) {
    headers[p].setName(p == 0 ? "beauty" : "normals");
    headers[p].setType(Imf::SCANLINEIMAGE);
    headers[p].compression() = Imf::ZIP_COMPRESSION;
    headers[p].channels().insert("R", Imf::Channel(Imf::HALF));
  }
  Imf::MultiPartOutputFile out(file, headers.data(), 2);
  for (int p = 0; p < 2; ++p) {
    Imf::OutputPart part(out, p);
    Planes planes;
    part.setFrameBuffer(frameBuffer(headers[p].dataWindow(), {"R"}, {Imf::HALF}, planes));
    part.writePixels(8);
  }
}

void deep(const char* file) {
  const int w = 8, h = 8;
  Imf::Header header(w, h);
  header.setType(Imf::DEEPSCANLINE);
  header.compression() = Imf::ZIPS_COMPRESSION;
  header.channels().insert("Z", Imf::Channel(Imf::FLOAT));
  std::vector<unsigned> counts(w * h, 1);
  std::vector<float> depth(w * h, 1.5f);
  std::vector<float*> pointers(w * h);
  for (int i = 0; i < w * h; ++i) pointers[i] = &depth[i];
  Imf::DeepFrameBuffer fb;
  fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(counts.data()),
                                       sizeof(unsigned), sizeof(unsigned) * w));
  fb.insert("Z", Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(pointers.data()),
                                sizeof(float*), sizeof(float*) * w, sizeof(float)));
  Imf::DeepScanLineOutputFile out(file, header);
  out.setFrameBuffer(fb);
  out.writePixels(h);
}

void subsampled(const char* file) {
  const int w = 8, h = 8;
  Imf::Header header(w, h);
  header.compression() = Imf::ZIP_COMPRESSION;
  header.channels().insert("Y", Imf::Channel(Imf::HALF));
  header.channels().insert("RY", Imf::Channel(Imf::HALF, 2, 2));
  std::vector<half> y(w * h, half(0.5f)), ry((w / 2) * (h / 2), half(0.1f));
  Imf::FrameBuffer fb;
  fb.insert("Y", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(y.data()), sizeof(half),
                            sizeof(half) * w));
  fb.insert("RY", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(ry.data()), sizeof(half),
                             sizeof(half) * (w / 2), 2, 2));
  Imf::OutputFile out(file, header);
  out.setFrameBuffer(fb);
  out.writePixels(h);
}

// --- PNG ---------------------------------------------------------------------------------

struct PngSpec {
  const char* file;
  int width, height, bitDepth, colorType;
  bool interlace = false;
  bool text = false;
  bool transparency = false;
  bool srgb = false;
};

bool writePng(const PngSpec& s) {
  std::FILE* f = std::fopen(s.file, "wb");
  if (!f) return false;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    return false;
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, png_uint_32(s.width), png_uint_32(s.height), s.bitDepth, s.colorType,
               s.interlace ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  int channels = 1;
  if (s.colorType == PNG_COLOR_TYPE_GRAY_ALPHA) channels = 2;
  if (s.colorType == PNG_COLOR_TYPE_RGB) channels = 3;
  if (s.colorType == PNG_COLOR_TYPE_RGB_ALPHA) channels = 4;
  std::vector<png_color> palette;
  std::vector<png_byte> alpha;
  if (s.colorType == PNG_COLOR_TYPE_PALETTE) {
    const int entries = 1 << s.bitDepth;
    for (int i = 0; i < entries; ++i)
      palette.push_back({png_byte(i * 255 / (entries - 1)), png_byte(255 - i * 255 / (entries - 1)),
                         png_byte(128)});
    png_set_PLTE(png, info, palette.data(), entries);
    if (s.transparency) {
      for (int i = 0; i < entries; ++i) alpha.push_back(png_byte(i * 255 / (entries - 1)));
      png_set_tRNS(png, info, alpha.data(), entries, nullptr);
    }
  } else if (s.transparency && s.colorType == PNG_COLOR_TYPE_GRAY) {
    png_color_16 key{};
    key.gray = 0;
    png_set_tRNS(png, info, nullptr, 0, &key);
  }
  if (s.srgb) png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_text text[3] = {};
  if (s.text) {
    text[0].compression = PNG_TEXT_COMPRESSION_NONE;
    text[0].key = const_cast<char*>("apparatus:stimulus");
    text[0].text = const_cast<char*>("hazy-gloss-0001");
    text[1].compression = PNG_TEXT_COMPRESSION_zTXt;
    text[1].key = const_cast<char*>("apparatus:params");
    text[1].text = const_cast<char*>("{\"alpha_w\": 0.1125, \"ratio_n\": 0.5}");
    text[2].compression = PNG_ITXT_COMPRESSION_zTXt;
    text[2].key = const_cast<char*>("apparatus:protocol");
    text[2].text = const_cast<char*>("hazy-gloss-rating \xc3\xa9");
    text[2].lang = const_cast<char*>("en");
    png_set_text(png, info, text, 3);
  }
  png_write_info(png, info);
  if (s.bitDepth == 16) png_set_swap(png);
  const std::size_t bitsPerRow = std::size_t(s.width) * channels * s.bitDepth;
  const std::size_t rowBytes = (bitsPerRow + 7) / 8;
  std::vector<png_byte> pixels(rowBytes * s.height);
  const int maxCode = (1 << s.bitDepth) - 1;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x)
      for (int c = 0; c < channels; ++c) {
        const unsigned code = unsigned(std::lround(pattern(x, y, c) * maxCode));
        const std::size_t sample = (std::size_t(x) * channels + c);
        png_byte* row = pixels.data() + std::size_t(y) * rowBytes;
        if (s.bitDepth == 16) {
          reinterpret_cast<std::uint16_t*>(row)[sample] = std::uint16_t(code);
        } else if (s.bitDepth == 8) {
          row[sample] = png_byte(code);
        } else {
          const std::size_t bit = sample * s.bitDepth;
          row[bit / 8] |= png_byte(code << (8 - s.bitDepth - bit % 8));
        }
      }
  std::vector<png_bytep> rows(s.height);
  for (int y = 0; y < s.height; ++y) rows[y] = pixels.data() + std::size_t(y) * rowBytes;
  png_write_image(png, rows.data());
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return std::fclose(f) == 0;
}

}  // namespace

int main() {
  const std::vector<std::string> rgba = {"R", "G", "B", "A"};
  const std::vector<Imf::PixelType> halves(4, Imf::HALF), floats(4, Imf::FLOAT);
  scanline("scanline-none-half.exr", 8, 8, Imf::NO_COMPRESSION, rgba, halves);
  scanline("scanline-rle-float.exr", 8, 8, Imf::RLE_COMPRESSION, rgba, floats);
  scanline("scanline-zips-mixed.exr", 8, 8, Imf::ZIPS_COMPRESSION, {"R", "G", "B", "id"},
           {Imf::HALF, Imf::HALF, Imf::HALF, Imf::UINT});
  scanline("scanline-zip-attributes.exr", 8, 8, Imf::ZIP_COMPRESSION, rgba, halves, {-3, -2},
           Imf::INCREASING_Y, true);
  scanline("scanline-piz-half.exr", 16, 16, Imf::PIZ_COMPRESSION, {"R", "G", "B"},
           {Imf::HALF, Imf::HALF, Imf::HALF});
  scanline("scanline-pxr24-float.exr", 8, 8, Imf::PXR24_COMPRESSION, {"R", "G", "B", "Z"}, floats);
  scanline("scanline-b44-half.exr", 8, 8, Imf::B44_COMPRESSION, rgba, halves);
  scanline("scanline-b44a-half.exr", 8, 8, Imf::B44A_COMPRESSION, rgba, halves);
  scanline("scanline-dwaa-half.exr", 16, 16, Imf::DWAA_COMPRESSION, {"R", "G", "B"},
           {Imf::HALF, Imf::HALF, Imf::HALF});
  scanline("scanline-dwab-half.exr", 16, 16, Imf::DWAB_COMPRESSION, {"R", "G", "B"},
           {Imf::HALF, Imf::HALF, Imf::HALF});
  scanline("scanline-gray-decreasing.exr", 8, 8, Imf::ZIP_COMPRESSION, {"Y"}, {Imf::HALF}, {0, 0},
           Imf::DECREASING_Y);
  tiled("tiled-one-level.exr", 16, 16, Imf::ONE_LEVEL, Imf::ZIP_COMPRESSION);
  tiled("tiled-mipmap.exr", 16, 16, Imf::MIPMAP_LEVELS, Imf::PIZ_COMPRESSION);
  tiled("tiled-ripmap.exr", 16, 8, Imf::RIPMAP_LEVELS, Imf::RLE_COMPRESSION);
  multiPart("multi-part.exr");
  deep("deep-scanline.exr");
  subsampled("subsampled-chroma.exr");

  const PngSpec pngs[] = {
      {"gray-1.png", 8, 8, 1, PNG_COLOR_TYPE_GRAY},
      {"gray-2.png", 8, 8, 2, PNG_COLOR_TYPE_GRAY},
      {"gray-4-trns.png", 8, 8, 4, PNG_COLOR_TYPE_GRAY, false, false, true},
      {"gray-8.png", 8, 8, 8, PNG_COLOR_TYPE_GRAY},
      {"gray-16.png", 8, 8, 16, PNG_COLOR_TYPE_GRAY},
      {"gray-alpha-8.png", 8, 8, 8, PNG_COLOR_TYPE_GRAY_ALPHA},
      {"gray-alpha-16.png", 8, 8, 16, PNG_COLOR_TYPE_GRAY_ALPHA},
      {"rgb-8-srgb.png", 8, 8, 8, PNG_COLOR_TYPE_RGB, false, false, false, true},
      {"rgb-16.png", 8, 8, 16, PNG_COLOR_TYPE_RGB},
      {"rgba-8-text.png", 8, 8, 8, PNG_COLOR_TYPE_RGB_ALPHA, false, true},
      {"rgba-16.png", 8, 8, 16, PNG_COLOR_TYPE_RGB_ALPHA},
      {"palette-8-trns.png", 8, 8, 8, PNG_COLOR_TYPE_PALETTE, false, false, true},
      {"palette-1.png", 8, 8, 1, PNG_COLOR_TYPE_PALETTE},
      {"rgb-8-interlaced.png", 11, 7, 8, PNG_COLOR_TYPE_RGB, true},
      {"gray-alpha-16-interlaced.png", 9, 5, 16, PNG_COLOR_TYPE_GRAY_ALPHA, true},
  };
  for (const auto& s : pngs)
    if (!writePng(s)) {
      std::fprintf(stderr, "cannot write %s\n", s.file);
      return 1;
    }
  return 0;
}
