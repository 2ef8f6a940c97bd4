#include "core/color.hpp"
#include "core/image_io.hpp"
#include "core/png_io.hpp"
#include "support/run_command.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace apparatus::core;

static Image ramp(std::vector<std::string> channels) {
  Image image(64, 9, channels);
  for (int c = 0; c < image.channelCount(); ++c)
    for (int y = 0; y < image.height(); ++y)
      for (int x = 0; x < image.width(); ++x)
        image.at(c, x, y) = float((x + 7 * y + 13 * c) % 64) / 63.0f;
  return image;
}

TEST_CASE("PNG 8 and 16 bit round trips for gray, RGB and RGBA", "[core][png]") {
  apparatus::test::TempDir dir;
  for (int bits : {8, 16}) {
    for (auto channels : std::vector<std::vector<std::string>>{{"Y"}, {"Y", "A"}, {"R", "G", "B"},
                                                             {"R", "G", "B", "A"}}) {
      Image image = ramp(channels);
      image.attributes()["stimulus_id"] = "s1";
      std::string file =
          dir / ("t" + std::to_string(bits) + std::to_string(channels.size()) + ".png");
      writePng(file, image, {bits, /*encodeSrgb=*/false});
      ImageInfo info = probeImage(file);
      CHECK(info.bitDepth == bits);
      CHECK(int(info.channels.size()) == int(channels.size()));
      Image back = readPng(file);
      REQUIRE(back.channelNames() == channels);
      CHECK(back.attributes().at("stimulus_id") == "s1");
      const double step = 1.0 / (bits == 16 ? 65535.0 : 255.0);
      for (const auto& name : channels) {
        auto a = image.channel(name), b = back.channel(name);
        for (std::size_t i = 0; i < a.size(); ++i)
          REQUIRE(std::abs(a[i] - b[i]) <= 0.5 * step + 1e-7);
      }
    }
  }
}

TEST_CASE("PNG sRGB encoding writes the exact curve's code values", "[core][png]") {
  apparatus::test::TempDir dir;
  Image image(3, 1, {"Y"});
  image.at(0, 0, 0) = 0.0f;
  image.at(0, 1, 0) = 0.18f;
  image.at(0, 2, 0) = 1.0f;
  writePng(dir / "s.png", image, {8, true});
  Image codes = readPng(dir / "s.png");
  CHECK(std::lround(codes.at(0, 0, 0) * 255) == 0);
  CHECK(std::lround(codes.at(0, 1, 0) * 255) == std::lround(linearToSrgb(0.18) * 255));  // 118
  CHECK(std::lround(codes.at(0, 2, 0) * 255) == 255);
  Image linear = readPng(dir / "s.png", {true});
  CHECK(linear.at(0, 1, 0) == Approx(srgbToLinear(118.0 / 255)).epsilon(1e-6));
}
