// Every damaged file in tests/data/images/bad/ must give its expected error, never a crash.
#include "core/error.hpp"
#include "core/exr_io.hpp"
#include "core/image_io.hpp"
#include "support/run_command.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

using namespace apparatus::core;

namespace {
struct BadImage {
  const char* file;
  const char* code;
  const char* message;  // a part of the message that must appear
};

const BadImage kBadImages[] = {
    {"empty.png", "image.unknown-format", "file is empty"},
    {"garbage.exr", "image.unknown-format", "not an OpenEXR or PNG file"},
    {"text.png", "image.unknown-format", "not an OpenEXR or PNG file"},
    {"truncated.exr", "image.corrupt", "unexpected end of file"},
    {"magic-only.exr", "image.corrupt", "the file ends inside the version field"},
    {"header-only.exr", "image.corrupt", "Error reading pixel data"},
    {"huge.exr", "image.too-large", "100000 x 100000"},
    {"truncated.png", "image.corrupt", "truncated PNG file: chunk 'IDAT' at byte 33"},
    {"bad-crc.png", "image.corrupt", "CRC error"},
    {"huge.png", "image.too-large", "100000 x 100000"},
    {"bad-bit-depth.png", "image.corrupt", "Invalid IHDR data"},
    {"short-idat.png", "image.corrupt", "Not enough image data"},
};

std::string badDir() { return std::string(APPARATUS_TEST_DATA) + "/images/bad/"; }
}  // namespace

TEST_CASE("corrupt and truncated images give their exact errors", "[core][image][bad]") {
  int checked = 0;
  for (const auto& bad : kBadImages) {
    const std::string path = badDir() + bad.file;
    INFO(bad.file);
    try {
      readImage(path);
      FAIL("no error for " << bad.file);
    } catch (const Error& e) {
      CHECK(e.code() == bad.code);
      CHECK_THAT(e.message(), Catch::Contains(bad.message));
      CHECK(e.location().file == path);
    }
    ++checked;
  }
  // Every file in the folder is listed above.
  int files = 0;
  for (auto& entry : std::filesystem::directory_iterator(badDir()))
    files += entry.path().extension() == ".png" || entry.path().extension() == ".exr";
  CHECK(files == checked);
}

TEST_CASE("too many EXR channels are refused before allocating", "[core][image][bad]") {
  apparatus::test::TempDir dir;
  std::vector<std::string> names;
  for (int i = 0; i < 80; ++i) names.push_back("c" + std::to_string(i));
  writeExr(dir / "many.exr", Image(4, 4, names));
  try {
    readExr(dir / "many.exr");
    FAIL("expected an error");
  } catch (const Error& e) {
    CHECK(e.code() == "image.too-many-channels");
  }
}
