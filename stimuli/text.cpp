#include "stimuli/text.hpp"

#include "core/error.hpp"
#include "core/file_io.hpp"

#include <stb_truetype.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace apparatus::stimuli {

struct TextRenderer::Font {
  std::string bytes;
  stbtt_fontinfo info{};
};

TextRenderer::TextRenderer(const std::filesystem::path& fontFile)
    : m_font(std::make_unique<Font>()) {
  m_font->bytes = core::readFile(fontFile, std::size_t(64) << 20);
  const auto* data = reinterpret_cast<const unsigned char*>(m_font->bytes.data());
  int offset = stbtt_GetFontOffsetForIndex(data, 0);
  if (offset < 0 || !stbtt_InitFont(&m_font->info, data, offset))
    throw core::Error("font.invalid", "not a TrueType font", core::FileLoc{fontFile.string()},
                      "install fonts-dejavu-core or set APPARATUS_FONT to a .ttf file");
}

TextRenderer::~TextRenderer() = default;
TextRenderer::TextRenderer(TextRenderer&&) noexcept = default;
TextRenderer& TextRenderer::operator=(TextRenderer&&) noexcept = default;

// Decodes UTF-8 into code points; invalid bytes become '?'.
static std::vector<int> codePoints(const std::string& text) {
  std::vector<int> out;
  for (std::size_t i = 0; i < text.size();) {
    unsigned char c = text[i];
    int extra = c < 0x80 ? 0 : (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : -1;
    if (extra < 0 || (extra > 0 && i + extra >= text.size())) {
      out.push_back('?');
      ++i;
      continue;
    }
    int cp = extra == 0 ? c : c & (0x3f >> extra);
    for (int k = 1; k <= extra; ++k) cp = (cp << 6) | (text[i + k] & 0x3f);
    out.push_back(cp);
    i += extra + 1;
  }
  return out;
}

int TextRenderer::measure(const std::string& text, double pixelHeight) const {
  float scale = stbtt_ScaleForPixelHeight(&m_font->info, float(pixelHeight));
  double width = 0;
  auto cps = codePoints(text);
  for (std::size_t i = 0; i < cps.size(); ++i) {
    int advance, lsb;
    stbtt_GetCodepointHMetrics(&m_font->info, cps[i], &advance, &lsb);
    width += advance * scale;
    if (i + 1 < cps.size())
      width += scale * stbtt_GetCodepointKernAdvance(&m_font->info, cps[i], cps[i + 1]);
  }
  return int(std::ceil(width));
}

void TextRenderer::draw(core::Image& image, const std::string& text, int x, int y,
                        double pixelHeight, float value) const {
  const stbtt_fontinfo* font = &m_font->info;
  float scale = stbtt_ScaleForPixelHeight(font, float(pixelHeight));
  int ascent, descent, lineGap;
  stbtt_GetFontVMetrics(font, &ascent, &descent, &lineGap);
  const int baseline = y + int(std::lround(ascent * scale));
  std::vector<int> targets;
  for (const char* name : {"R", "G", "B", "Y"})
    if (int c = image.channelIndex(name); c >= 0) targets.push_back(c);
  double pen = x;
  auto cps = codePoints(text);
  std::vector<unsigned char> bitmap;
  for (std::size_t i = 0; i < cps.size(); ++i) {
    int advance, lsb;
    stbtt_GetCodepointHMetrics(font, cps[i], &advance, &lsb);
    float shift = float(pen - std::floor(pen));
    int x0, y0, x1, y1;
    stbtt_GetCodepointBitmapBoxSubpixel(font, cps[i], scale, scale, shift, 0, &x0, &y0, &x1, &y1);
    int w = x1 - x0, h = y1 - y0;
    if (w > 0 && h > 0) {
      bitmap.assign(std::size_t(w) * h, 0);
      stbtt_MakeCodepointBitmapSubpixel(font, bitmap.data(), w, h, w, scale, scale, shift, 0,
                                        cps[i]);
      for (int by = 0; by < h; ++by) {
        int py = baseline + y0 + by;
        if (py < 0 || py >= image.height()) continue;
        for (int bx = 0; bx < w; ++bx) {
          int px = int(std::floor(pen)) + x0 + bx;
          if (px < 0 || px >= image.width()) continue;
          float coverage = bitmap[std::size_t(by) * w + bx] / 255.0f;
          for (int c : targets) {
            float& dst = image.at(c, px, py);
            dst = dst * (1 - coverage) + value * coverage;
          }
        }
      }
    }
    pen += advance * scale;
    if (i + 1 < cps.size()) pen += scale * stbtt_GetCodepointKernAdvance(font, cps[i], cps[i + 1]);
  }
}

}  // namespace apparatus::stimuli
