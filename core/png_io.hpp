// PNG reading and writing with libpng's full (not simplified) API: 8 and 16 bit, gray,
// gray+alpha, RGB and RGBA, with the exact sRGB transfer curve applied on request.
//
// Channel mapping. Reading gives "Y" (+"A") for gray files and "R","G","B" (+"A") otherwise;
// palette and low-bit gray files are expanded. Writing picks RGB when the image has R, G and B,
// gray when it has Y (or a single channel), and adds alpha when the image has A.
// Values are code / (2^bits - 1) in [0, 1]. Text chunks carry the image's attributes.
#pragma once

#include "core/image.hpp"
#include "core/image_info.hpp"

#include <filesystem>
#include <string>
#include <string_view>

namespace apparatus::core {

struct PngReadOptions {
  // Apply the sRGB decoding curve to colour channels, giving linear values; alpha stays as is.
  bool decodeSrgb = false;
};

struct PngWriteOptions {
  int bitDepth = 8;         // 8 or 16
  // Apply the sRGB encoding curve to colour channels (the image holds linear values) and mark
  // the file as sRGB. When false the values are written as given (already display-referred).
  bool encodeSrgb = true;
  // Mark the file as sRGB even though encodeSrgb is false (the values were encoded already).
  bool tagSrgb = false;
  bool includeAlpha = true;
};

Image readPng(const std::filesystem::path& path, const PngReadOptions& options = {},
              const ImageLimits& limits = {});
Image readPngMemory(std::string_view bytes, const std::string& name,
                    const PngReadOptions& options = {}, const ImageLimits& limits = {});
void writePng(const std::filesystem::path& path, const Image& image,
              const PngWriteOptions& options = {});

ImageInfo probePngMemory(std::string_view bytes, const std::string& name);

}  // namespace apparatus::core
