#include "core/error.hpp"
#include "core/exr_io.hpp"
#include "core/file_io.hpp"
#include "core/image_io.hpp"
#include "support/run_command.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace apparatus::core;

static Image makeTestImage() {
  Image image(37, 23, {"R", "G", "B", "A", "N.x", "N.y", "N.z", "Z", "halo.R"});
  for (int c = 0; c < image.channelCount(); ++c)
    for (int y = 0; y < image.height(); ++y)
      for (int x = 0; x < image.width(); ++x)
        image.at(c, x, y) = float(std::sin(0.1 * x + 0.37 * y + c) * (c + 1));
  image.attributes()["stimulus_id"] = "alpha_w-0.2_ratio_n-0.5-ab12";
  image.attributes()["params"] = R"({"alpha_w":0.2,"ratio_n":0.5})";
  return image;
}

TEST_CASE("EXR round trip keeps every float channel and metadata exactly", "[core][exr]") {
  apparatus::test::TempDir dir;
  Image image = makeTestImage();
  writeExr(dir / "a.exr", image);
  Image back = readExr(dir / "a.exr");
  REQUIRE(back.width() == image.width());
  REQUIRE(back.height() == image.height());
  for (const auto& name : image.channelNames()) {
    REQUIRE(back.hasChannel(name));
    auto a = image.channel(name), b = back.channel(name);
    for (std::size_t i = 0; i < a.size(); ++i) REQUIRE(a[i] == b[i]);
  }
  CHECK(back.attributes().at("stimulus_id") == "alpha_w-0.2_ratio_n-0.5-ab12");
  CHECK(back.attributes().at("params") == R"({"alpha_w":0.2,"ratio_n":0.5})");
}

TEST_CASE("EXR half channels round within half precision; Z stays float", "[core][exr]") {
  apparatus::test::TempDir dir;
  Image image = makeTestImage();
  writeExr(dir / "h.exr", image, {ExrPixelType::Half});
  ImageInfo info = probeImage(dir / "h.exr");
  CHECK(info.format == "exr");
  for (const auto& c : info.channels) CHECK(c.type == (c.name == "Z" ? "float" : "half"));
  Image back = readExr(dir / "h.exr");
  auto a = image.channel("R"), b = back.channel("R");
  for (std::size_t i = 0; i < a.size(); ++i)
    REQUIRE(std::abs(a[i] - b[i]) <= 1e-3f * std::abs(a[i]) + 1e-7f);
  auto za = image.channel("Z"), zb = back.channel("Z");
  for (std::size_t i = 0; i < za.size(); ++i) REQUIRE(za[i] == zb[i]);
}

TEST_CASE("an EXR copied with new attributes is the file writing it would give", "[core][exr]") {
  // A rock's second frame of a pose copies the first's compressed pixels under its own header.
  apparatus::test::TempDir dir;
  Image image = makeTestImage();
  writeExr(dir / "first.exr", image, {ExrPixelType::Half});
  Image second = image;
  second.attributes()["stimulus_id"] = "another";
  second.attributes()["frame"] = "23";
  writeExr(dir / "written.exr", second, {ExrPixelType::Half});
  copyExrWithAttributes(dir / "first.exr", dir / "copied.exr", second.attributes());
  CHECK(readFile(dir / "copied.exr") == readFile(dir / "written.exr"));
  CHECK(readExr(dir / "copied.exr").attributes().at("frame") == "23");
  // A source that is not an EXR is an error naming it; nothing is left at the target.
  writeFileAtomic(dir / "bad.exr", "not an EXR file at all");
  try {
    copyExrWithAttributes(dir / "bad.exr", dir / "out.exr", {});
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(e.code() == "image.not-exr");
    CHECK(e.format().find("bad.exr") != std::string::npos);
  }
  CHECK(!std::filesystem::exists(dir / "out.exr"));
}

TEST_CASE("EXR reader applies the image limits", "[core][exr]") {
  apparatus::test::TempDir dir;
  writeExr(dir / "a.exr", makeTestImage());
  ImageLimits tight;
  tight.maxWidth = 16;
  try {
    readExr(dir / "a.exr", tight);
    FAIL("expected an error");
  } catch (const Error& e) {
    CHECK(e.code() == "image.too-large");
  }
}

TEST_CASE("the shipped light probes decode", "[core][exr]") {
  for (const char* name : {"venice", "studio", "forest", "lobby"}) {
    Image probe = readExr(std::string(APPARATUS_SOURCE_DIR) + "/assets/envmaps/" + name + ".exr");
    CHECK(probe.width() == 512);
    CHECK(probe.height() == 256);
    CHECK(probe.hasChannel("R"));
  }
}
