// The image readers against the files they meet: the seed images (tests/data/images/seeds, one
// per feature: every OpenEXR compression, tiled and mip/ripmapped files, every PNG colour type
// and bit depth) read with their sizes and pixel values; hostile OpenEXR headers built byte by
// byte are refused by the header scan (core/exr_header.hpp) before OpenEXR allocates what they
// ask for; and every input the fuzzers found (tests/data/fuzz/TARGET, listed in its EXPECTED
// file) gives its expected error (image readers, display profiles and observer models).
#include "core/error.hpp"
#include "core/exr_header.hpp"
#include "core/exr_io.hpp"
#include "core/file_io.hpp"
#include "core/png_io.hpp"
#include "experiments/display_profile.hpp"
#include "experiments/observer.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace apparatus;
using namespace apparatus::core;
namespace fs = std::filesystem;

namespace {

const fs::path kSeeds = fs::path(APPARATUS_TEST_DATA) / "images/seeds";
const fs::path kFuzzData = fs::path(APPARATUS_TEST_DATA) / "fuzz";

// The value make-seeds.cpp writes at (x, y) of its channel number c (data-window relative).
float pattern(int x, int y, int c) {
  return 0.1f + 0.8f * float((x * 7 + y * 13 + c * 29) % 37) / 36.0f;
}

std::string errorCode(const std::function<void()>& f, std::string* message = nullptr) {
  try {
    f();
  } catch (const Error& e) {
    if (message) *message = e.message();
    return e.code();
  }
  return "ok";
}

// --- a little OpenEXR header writer (the layout of the file format document) ---------------

void putInt(std::string& out, std::int32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(char((std::uint32_t(v) >> (8 * i)) & 0xff));
}

struct ExrBytes {
  std::string bytes;
  explicit ExrBytes(int flags = 0) {
    bytes = std::string("\x76\x2f\x31\x01", 4);
    putInt(bytes, 2 | flags);
  }
  ExrBytes& attribute(const std::string& name, const std::string& type, const std::string& value,
                      std::int32_t declaredSize = -1) {
    bytes += name + '\0' + type + '\0';
    putInt(bytes, declaredSize >= 0 ? declaredSize : std::int32_t(value.size()));
    bytes += value;
    return *this;
  }
  ExrBytes& channels(const std::vector<std::string>& names, std::int32_t sampling = 1) {
    std::string list;
    for (const auto& n : names) {
      list += n + '\0';
      putInt(list, 1);  // HALF
      list += std::string(4, '\0');
      putInt(list, sampling);
      putInt(list, sampling);
    }
    list.push_back('\0');
    return attribute("channels", "chlist", list);
  }
  ExrBytes& window(std::int32_t x0, std::int32_t y0, std::int32_t x1, std::int32_t y1) {
    std::string box;
    for (std::int32_t v : {x0, y0, x1, y1}) putInt(box, v);
    attribute("dataWindow", "box2i", box);
    return attribute("displayWindow", "box2i", box);
  }
  ExrBytes& compression(int c) {
    return attribute("compression", "compression", std::string(1, char(c)));
  }
  ExrBytes& tiles(std::int32_t w, std::int32_t h, int mode) {
    std::string t;
    putInt(t, w);
    putInt(t, h);
    t.push_back(char(mode));
    return attribute("tiles", "tiledesc", t);
  }
  // The standard attributes OpenEXR requires besides the ones above.
  ExrBytes& rest() {
    std::string one;
    const float f = 1.0f;
    one.assign(reinterpret_cast<const char*>(&f), 4);
    attribute("lineOrder", "lineOrder", std::string(1, '\0'));
    attribute("pixelAspectRatio", "float", one);
    attribute("screenWindowCenter", "v2f", std::string(8, '\0'));
    return attribute("screenWindowWidth", "float", one);
  }
  ExrBytes& end(std::size_t offsetTableBytes = 0) {
    bytes.push_back('\0');
    bytes += std::string(offsetTableBytes, '\0');
    return *this;
  }
};

std::string readExrCode(const std::string& bytes, std::string* message = nullptr) {
  return errorCode([&] { (void)readExrMemory(bytes, "hostile.exr"); }, message);
}

}  // namespace

TEST_CASE("every seed OpenEXR file reads with its size, channels and values",
          "[hardening][image][seeds]") {
  struct Seed {
    const char* file;
    int width, height;
    std::vector<std::string> channels;  // in OpenEXR's (sorted) order
    std::vector<int> patternIndex;  // make-seeds.cpp's channel number of each, -1: not the pattern
    int compression;
    bool tiled;
    float tolerance;  // half rounding, or the loss of a lossy compression
  };
  const std::vector<std::string> rgba{"A", "B", "G", "R"}, rgb{"B", "G", "R"};
  const Seed seeds[] = {
      {"scanline-none-half.exr", 8, 8, rgba, {3, 2, 1, 0}, 0, false, 1e-3f},
      {"scanline-rle-float.exr", 8, 8, rgba, {3, 2, 1, 0}, 1, false, 1e-6f},
      {"scanline-zips-mixed.exr", 8, 8, {"B", "G", "R", "id"}, {2, 1, 0, -1}, 2, false, 1e-3f},
      {"scanline-zip-attributes.exr", 8, 8, rgba, {3, 2, 1, 0}, 3, false, 1e-3f},
      {"scanline-piz-half.exr", 16, 16, rgb, {2, 1, 0}, 4, false, 1e-3f},
      {"scanline-pxr24-float.exr", 8, 8, {"B", "G", "R", "Z"}, {2, 1, 0, 3}, 5, false, 1e-4f},
      {"scanline-b44-half.exr", 8, 8, rgba, {3, 2, 1, 0}, 6, false, 0.05f},
      {"scanline-b44a-half.exr", 8, 8, rgba, {3, 2, 1, 0}, 7, false, 0.05f},
      {"scanline-dwaa-half.exr", 16, 16, rgb, {2, 1, 0}, 8, false, 0.1f},
      {"scanline-dwab-half.exr", 16, 16, rgb, {2, 1, 0}, 9, false, 0.1f},
      {"scanline-gray-decreasing.exr", 8, 8, {"Y"}, {0}, 3, false, 1e-3f},
      {"tiled-one-level.exr", 16, 16, rgb, {2, 1, 0}, 3, true, 1e-3f},
      {"tiled-mipmap.exr", 16, 16, rgb, {2, 1, 0}, 4, true, 1e-3f},
      {"tiled-ripmap.exr", 16, 8, rgb, {2, 1, 0}, 1, true, 1e-3f},
  };
  for (const auto& s : seeds) {
    INFO(s.file);
    const std::string bytes = readFile(kSeeds / s.file);
    const ExrHeaderScan scan = scanExrHeader(bytes, s.file, ImageLimits{});
    CHECK(scan.width == s.width);
    CHECK(scan.height == s.height);
    CHECK(scan.channels == s.channels);
    CHECK(scan.compression == s.compression);
    CHECK(scan.tiled == s.tiled);
    const Image image = readExrMemory(bytes, s.file);
    REQUIRE(image.width() == s.width);
    REQUIRE(image.height() == s.height);
    REQUIRE(image.channelNames() == s.channels);
    double worst = 0;
    for (int c = 0; c < image.channelCount(); ++c) {
      const auto plane = image.channel(c);
      for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
          const float v = plane[std::size_t(y) * s.width + x];
          const float want = s.patternIndex[c] >= 0 ? pattern(x, y, s.patternIndex[c])
                                                    : float(x + y * s.width);  // the uint channel
          worst = std::max(worst, double(std::abs(v - want)));
        }
    }
    CHECK(worst <= s.tolerance);
  }
  // The string attributes survive; the shifted data window reads from its corner.
  const Image attributed = readExr(kSeeds / "scanline-zip-attributes.exr");
  CHECK(attributed.attributes().at("apparatus:stimulus") == "hazy-gloss-0001");
}

TEST_CASE("multi-part, deep and subsampled OpenEXR files are refused as unsupported",
          "[hardening][image][seeds]") {
  for (const char* file : {"multi-part.exr", "deep-scanline.exr", "subsampled-chroma.exr"}) {
    INFO(file);
    std::string message;
    CHECK(errorCode([&] { (void)readExr(kSeeds / file); }, &message) == "image.unsupported");
    CHECK_THAT(message, Catch::Contains("supported"));
  }
}

TEST_CASE("every seed PNG file reads with its size and channels, values in [0, 1]",
          "[hardening][image][seeds]") {
  struct Seed {
    const char* file;
    int width, height;
    std::vector<std::string> channels;
  };
  const std::vector<std::string> y{"Y"}, ya{"Y", "A"}, rgb{"R", "G", "B"}, rgba{"R", "G", "B", "A"};
  const Seed seeds[] = {
      {"gray-1.png", 8, 8, y},          {"gray-2.png", 8, 8, y},
      {"gray-4-trns.png", 8, 8, ya},    {"gray-8.png", 8, 8, y},
      {"gray-16.png", 8, 8, y},         {"gray-alpha-8.png", 8, 8, ya},
      {"gray-alpha-16.png", 8, 8, ya},  {"rgb-8-srgb.png", 8, 8, rgb},
      {"rgb-16.png", 8, 8, rgb},        {"rgba-8-text.png", 8, 8, rgba},
      {"rgba-16.png", 8, 8, rgba},      {"palette-8-trns.png", 8, 8, rgba},
      {"palette-1.png", 8, 8, rgb},     {"rgb-8-interlaced.png", 11, 7, rgb},
      {"gray-alpha-16-interlaced.png", 9, 5, ya},
  };
  int files = 0;
  for (const auto& entry : fs::directory_iterator(kSeeds))
    files += entry.path().extension() == ".png";
  CHECK(files == int(std::size(seeds)));
  for (const auto& s : seeds) {
    INFO(s.file);
    const std::string bytes = readFile(kSeeds / s.file);
    const ImageInfo info = probePngMemory(bytes, s.file);
    CHECK(info.width == s.width);
    CHECK(info.height == s.height);
    for (bool decode : {false, true}) {
      PngReadOptions options;
      options.decodeSrgb = decode;
      const Image image = readPngMemory(bytes, s.file, options);
      REQUIRE(image.width() == s.width);
      REQUIRE(image.height() == s.height);
      CHECK(image.channelNames() == s.channels);
      float lo = 1, hi = 0;
      for (int c = 0; c < image.channelCount(); ++c)
        for (float v : image.channel(c)) {
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
      CHECK(lo >= 0.0f);
      CHECK(hi <= 1.0f);
      CHECK(hi > lo);  // a pattern, not a blank
    }
  }
}

TEST_CASE("hostile OpenEXR headers are refused before OpenEXR allocates what they ask for",
          "[hardening][image][exr-header]") {
  std::string message;
  SECTION("a valid hand-built header reaches OpenEXR, which reads its missing pixels as corrupt") {
    // 8 lines of ZIP need 1 chunk; the offset table is there but points nowhere.
    const auto exr = ExrBytes().channels({"R"}).compression(3).window(0, 0, 7, 7).rest().end(8);
    const ExrHeaderScan scan = scanExrHeader(exr.bytes, "hand.exr", ImageLimits{});
    CHECK(scan.chunks == 1);
    CHECK(scan.channels == std::vector<std::string>{"R"});
    CHECK(readExrCode(exr.bytes) == "image.corrupt");
  }
  SECTION("a 16384 x 16384 image in 1 x 1 tiles (a 2 GiB offset table) in a few hundred bytes") {
    const auto exr = ExrBytes(0x200).channels({"R"}).compression(0).window(0, 0, 16383, 16383)
                         .tiles(1, 1, 0).rest().end(64);
    CHECK(exr.bytes.size() < 400);
    CHECK(readExrCode(exr.bytes, &message) == "image.corrupt");
    CHECK_THAT(message, Catch::Contains("268435456 chunks"));
    CHECK_THAT(message, Catch::Contains("only 64 bytes follow the header"));
  }
  SECTION("a mipmapped tiled header counts the tiles of every level") {
    // 16 x 16 in 8 x 8 tiles: 4 + 1 + 1 + 1 + 1 chunks over levels 16, 8, 4, 2, 1.
    const auto exr = ExrBytes(0x200).channels({"R"}).compression(0).window(0, 0, 15, 15)
                         .tiles(8, 8, 1).rest().end(8 * 8);
    CHECK(scanExrHeader(exr.bytes, "mip.exr", ImageLimits{}).chunks == 8);
    const auto shortTable = ExrBytes(0x200).channels({"R"}).compression(0).window(0, 0, 15, 15)
                                .tiles(8, 8, 1).rest().end(7 * 8);
    CHECK(readExrCode(shortTable.bytes) == "image.corrupt");
  }
  SECTION("a scanline image taller than its offset table") {
    const auto exr =
        ExrBytes().channels({"R", "G"}).compression(0).window(0, 0, 99, 9999).rest().end(80);
    CHECK(readExrCode(exr.bytes, &message) == "image.corrupt");
    CHECK_THAT(message, Catch::Contains("10000 chunks"));
  }
  SECTION("an attribute that claims more bytes than the file holds") {
    const auto exr = ExrBytes().attribute("blob", "opaque", "abc", 0x7fffff00).end();
    CHECK(readExrCode(exr.bytes, &message) == "image.corrupt");
    CHECK_THAT(message, Catch::Contains("claims 2147483392 bytes"));
  }
  SECTION("a negative attribute size") {
    const auto exr = ExrBytes().attribute("blob", "opaque", "abc", 0x7fffffff).end();
    std::string bytes = exr.bytes;
    bytes[4 + 4 + 5 + 7 + 3] = char(0xff);  // the top byte of the size: negative
    CHECK(readExrCode(bytes) == "image.corrupt");
  }
  SECTION("a fixed-size attribute whose declared size is not its type's") {
    // OpenEXR reads 16 bytes of a box2i whatever the file says: the scan and OpenEXR would
    // disagree on where the next attribute starts.
    std::string box;
    for (std::int32_t v : {0, 0, 7, 7}) putInt(box, v);
    const auto exr =
        ExrBytes().channels({"R"}).attribute("dataWindow", "box2i", box + "xxxx").rest().end(64);
    CHECK(readExrCode(exr.bytes, &message) == "image.corrupt");
    CHECK_THAT(message, Catch::Contains("is 20 bytes instead of 16"));
  }
  SECTION("a preview whose pixels do not fill it (OpenEXR would allocate width x height x 4)") {
    std::string preview;
    putInt(preview, 65535);
    putInt(preview, 65535);
    preview += "rgba";
    const auto exr =
        ExrBytes().channels({"R"}).attribute("preview", "preview", preview).rest().end(64);
    CHECK(readExrCode(exr.bytes, &message) == "image.corrupt");
    CHECK_THAT(message, Catch::Contains("65535 x 65535"));
  }
  SECTION("a string list whose strings run past its end") {
    std::string list;
    putInt(list, 1000000);
    list += "abc";
    const auto exr =
        ExrBytes().channels({"R"}).attribute("names", "stringvector", list).rest().end(64);
    CHECK(readExrCode(exr.bytes) == "image.corrupt");
  }
  SECTION("a name longer than OpenEXR's 255 characters") {
    const auto exr = ExrBytes().attribute(std::string(300, 'n'), "int", "abcd").end();
    CHECK(readExrCode(exr.bytes, &message) == "image.corrupt");
    CHECK_THAT(message, Catch::Contains("longer than 255 characters"));
  }
  SECTION("more channels than the limit") {
    std::vector<std::string> names;
    for (int i = 0; i < 65; ++i) names.push_back("c" + std::to_string(100 + i));
    const auto exr = ExrBytes().channels(names).compression(0).window(0, 0, 7, 7).rest().end(64);
    CHECK(readExrCode(exr.bytes) == "image.too-many-channels");
  }
  SECTION("width x height x channels beyond maxSamples, each within its own limit") {
    const auto exr = ExrBytes().channels({"A", "B", "G", "R", "Z"}).compression(0)
                         .window(0, 0, 16383, 16383).rest().end(64);
    CHECK(readExrCode(exr.bytes, &message) == "image.too-large");
    CHECK_THAT(message, Catch::Contains("more than the limit of 1073741824"));
  }
  SECTION("a data window far beyond int range once OpenEXR adds to it") {
    const auto exr =
        ExrBytes().channels({"R"}).compression(0).window(-2000000000, 0, 7, 7).rest().end(64);
    CHECK(readExrCode(exr.bytes, &message) == "image.corrupt");
    CHECK_THAT(message, Catch::Contains("beyond +-2^30"));
  }
  SECTION("subsampled channels, unknown compression, zero tiles, bad version flags") {
    CHECK(readExrCode(ExrBytes().channels({"R"}, 2).window(0, 0, 7, 7).rest().end(64).bytes) ==
          "image.unsupported");
    CHECK(readExrCode(
              ExrBytes().channels({"R"}).compression(42).window(0, 0, 7, 7).rest().end(64).bytes) ==
          "image.corrupt");
    CHECK(readExrCode(ExrBytes(0x200)
                          .channels({"R"})
                          .window(0, 0, 7, 7)
                          .tiles(0, 8, 0)
                          .rest()
                          .end(64)
                          .bytes) == "image.corrupt");
    CHECK(readExrCode(ExrBytes(0x4000).end().bytes) == "image.corrupt");
    CHECK(readExrCode(ExrBytes(0x1000).end().bytes) == "image.unsupported");
    CHECK(readExrCode(ExrBytes(0x800).end().bytes) == "image.unsupported");
  }
  SECTION("the probe scans the header too") {
    const auto exr = ExrBytes(0x200).channels({"R"}).compression(0).window(0, 0, 16383, 16383)
                         .tiles(1, 1, 0).rest().end(64);
    CHECK(errorCode([&] { (void)probeExrMemory(exr.bytes, "hostile.exr"); }) == "image.corrupt");
  }
}

TEST_CASE("every input the fuzzers found gives its expected error",
          "[hardening][fuzz-regressions]") {
  // Each folder holds the inputs of one fuzz target and an EXPECTED file with one line per
  // input: "FILE CODE [TEXT]" (CODE: the error code, or "ok" when the input must read; TEXT, if
  // given: a part of the message, so that the check tells the fixed error from the old one).
  int checked = 0;
  for (const auto& folder : fs::directory_iterator(kFuzzData)) {
    if (!folder.is_directory()) continue;
    const std::string target = folder.path().filename().string();
    INFO(target);
    std::ifstream expected(folder.path() / "EXPECTED");
    REQUIRE(expected);
    std::map<std::string, std::string> codes, texts;
    for (std::string line; std::getline(expected, line);) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream fields(line);
      std::string file, code;
      fields >> file >> code;
      codes[file] = code;
      std::getline(fields >> std::ws, texts[file]);
    }
    for (const auto& entry : fs::directory_iterator(folder.path())) {
      const std::string file = entry.path().filename().string();
      if (file == "EXPECTED") continue;
      INFO(file);
      REQUIRE(codes.count(file) == 1);
      const std::string bytes = readFile(entry.path());
      std::string code, message;
      if (target == "fuzz_exr") {
        code = errorCode([&] {
          (void)probeExrMemory(bytes, file);
          (void)readExrMemory(bytes, file);
        }, &message);
      } else if (target == "fuzz_png") {
        code = errorCode([&] {
          (void)probePngMemory(bytes, file);
          (void)readPngMemory(bytes, file, {});
        }, &message);
      } else if (target == "fuzz_display_profile") {
        code = errorCode([&] { (void)experiments::parseDisplayProfile(bytes, file); }, &message);
      } else if (target == "fuzz_observer") {
        code = errorCode([&] { (void)experiments::parseObserverModel(bytes, file); }, &message);
      } else {
        FAIL("no reader for the fuzz target " << target);
      }
      CHECK(code == codes[file]);
      CHECK_THAT(message, Catch::Contains(texts[file]));
      ++checked;
    }
    CHECK(checked > 0);
  }
}
