#include "experiments/screens_ui.hpp"

#include "core/error.hpp"

#include <fmt/format.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <cmath>

namespace apparatus::experiments {

namespace {

ImU32 gray(float code, float alpha = 1.0f) {
  return ImGui::ColorConvertFloat4ToU32(ImVec4(code, code, code, alpha));
}

// Latin-1 plus the arrows used as key labels, the ellipsis and the en dash.
const ImWchar kGlyphRanges[] = {0x0020, 0x00FF, 0x2013, 0x2014, 0x2026, 0x2026, 0x2190, 0x2193, 0};

}  // namespace

UiPalette makePalette(const std::array<float, 3>& backgroundCode) {
  const float bg = (backgroundCode[0] + backgroundCode[1] + backgroundCode[2]) / 3.0f;
  const bool light = bg > 0.45f;
  // Text and controls contrast with the background; everything stays achromatic.
  const float ink = light ? 0.05f : 0.95f;
  auto towardInk = [&](float t) { return bg + (ink - bg) * t; };
  UiPalette p;
  p.background = ImGui::ColorConvertFloat4ToU32(
      ImVec4(backgroundCode[0], backgroundCode[1], backgroundCode[2], 1.0f));
  p.text = gray(ink);
  p.textMuted = gray(towardInk(0.6f));
  p.track = gray(towardInk(0.7f));
  p.marker = gray(ink);
  p.focus = gray(towardInk(0.45f));
  const float buttonFace = light ? std::min(1.0f, bg + 0.18f) : std::max(0.0f, bg - 0.18f);
  p.button = gray(buttonFace);
  p.buttonHover =
      gray(light ? std::min(1.0f, buttonFace + 0.08f) : std::max(0.0f, buttonFace - 0.08f));
  p.buttonText = gray(ink);
  p.buttonDisabled = gray(towardInk(0.08f));
  p.buttonTextDisabled = gray(towardInk(0.35f));
  p.overlay = gray(0.0f, 0.55f);
  p.panel = gray(light ? std::min(1.0f, bg + 0.1f) : std::max(0.0f, bg - 0.1f));
  return p;
}

Ui::Ui(int width, int height, const std::filesystem::path& fontFile, const UiPalette& palette)
    : m_width(width), m_height(height), m_palette(palette) {
  IMGUI_CHECKVERSION();
  m_context = ImGui::CreateContext();
  ImGui::SetCurrentContext(m_context);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.LogFilename = nullptr;
  io.ConfigFlags |= ImGuiConfigFlags_NoMouseCursorChange;
  io.DisplaySize = ImVec2(float(width), float(height));

  m_bodyPx = std::clamp(std::round(float(height) / 34.0f), 18.0f, 44.0f);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(fontFile, ec)) {
    ImGui::DestroyContext(m_context);
    throw core::Error("display.font", "the screen font does not exist", {fontFile.string(), 0, 0},
                      "install fonts-dejavu-core, or point APPARATUS_FONT at a TrueType font");
  }
  ImFontConfig config;
  config.OversampleH = 2;
  config.OversampleV = 2;
  const std::string path = fontFile.string();
  m_body = io.Fonts->AddFontFromFileTTF(path.c_str(), m_bodyPx, &config, kGlyphRanges);
  m_title = io.Fonts->AddFontFromFileTTF(path.c_str(), std::round(m_bodyPx * 1.4f), &config,
                                         kGlyphRanges);
  m_small = io.Fonts->AddFontFromFileTTF(path.c_str(), std::round(m_bodyPx * 0.75f), &config,
                                         kGlyphRanges);
  if (!m_body || !m_title || !m_small) {
    ImGui::DestroyContext(m_context);
    throw core::Error("display.font", "the screen font cannot be read", {path, 0, 0},
                      "use a TrueType (.ttf) font file");
  }
  io.FontDefault = m_body;
  // Screens measure text while laying themselves out, before their first frame: the glyph
  // metrics must exist from the start (the backend uploads the texture at the first frame).
  io.Fonts->Build();

  ImGuiStyle& style = ImGui::GetStyle();
  style.WindowPadding = ImVec2(0, 0);
  style.WindowBorderSize = 0;
  style.WindowRounding = 0;
  style.FrameRounding = 6;
  style.AntiAliasedLines = true;
  style.AntiAliasedFill = true;
  style.Colors[ImGuiCol_WindowBg] = ImVec4(0, 0, 0, 0);
  style.Colors[ImGuiCol_Text] = ImGui::ColorConvertU32ToFloat4(palette.text);

  if (!ImGui_ImplOpenGL3_Init("#version 330 core")) {
    ImGui::DestroyContext(m_context);
    throw core::InternalError("the Dear ImGui OpenGL 3 renderer did not initialise");
  }
}

Ui::~Ui() {
  ImGui::SetCurrentContext(m_context);
  if (m_inFrame) ImGui::EndFrame();
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext(m_context);
}

// Whether e is refused as a press stamped before acceptFromNs, or as the repeat or release
// of one (see beginFrame); updates the keys and buttons held since a refused press.
bool Ui::refuse(const InputEvent& e, std::int64_t acceptFromNs) {
  switch (e.type) {
    case InputType::KeyDown:
      if (e.key == key::kEscape && m_escapeOpens) return false;
      if (e.timeNs >= acceptFromNs) {
        m_keyPressNs[e.key] = e.timeNs;
        return false;
      }
      m_keyPressNs[e.key] = kAcceptNone;  // refused: its repeats are refused too
      m_refusedEvents.push_back(e);
      return true;
    case InputType::KeyRepeat: {
      // A repeat acts only for a press made since the screen was shown: a key held from the
      // screen before (Right held while Enter ended the last trial) does not step this one.
      if ((e.key == key::kEscape && m_escapeOpens) || acceptFromNs == kAcceptAll) return false;
      const auto it = m_keyPressNs.find(e.key);
      return it == m_keyPressNs.end() || it->second == kAcceptNone || it->second < acceptFromNs ||
             e.timeNs < acceptFromNs;
    }
    case InputType::KeyUp:
      m_keyPressNs.erase(e.key);
      return false;  // applied: nothing acts on a release alone
    case InputType::MouseDown:
    case InputType::MouseUp: {
      const unsigned bit = e.button >= 0 && e.button < 32 ? 1u << e.button : 0u;
      if (e.type == InputType::MouseUp) {
        if (!(m_refusedButtons & bit)) return false;
        m_refusedButtons &= ~bit;
        return true;  // the release of a refused press would complete a click
      }
      if (e.timeNs >= acceptFromNs) return false;
      m_refusedButtons |= bit;
      m_refusedEvents.push_back(e);
      return true;
    }
    case InputType::FocusLost:
      // Keys held when the window loses focus never report their release.
      m_keyPressNs.clear();
      m_refusedButtons = 0;
      return false;
    default:
      return false;
  }
}

void Ui::beginFrame(const std::vector<InputEvent>& events, std::int64_t nowNs,
                    std::int64_t acceptFromNs, bool escapeOpens) {
  ImGui::SetCurrentContext(m_context);
  m_escapeOpens = escapeOpens;
  ImGuiIO& io = ImGui::GetIO();
  m_pending.insert(m_pending.end(), events.begin(), events.end());
  m_frameEvents.clear();
  m_refusedEvents.clear();
  m_lastReleaseNs = 0;
  m_lastPressNs = 0;
  bool buttonChanged = false;
  while (!m_pending.empty()) {
    const InputEvent& e = m_pending.front();
    if (refuse(e, acceptFromNs)) {
      m_pending.pop_front();
      continue;
    }
    const bool isButton = e.type == InputType::MouseDown || e.type == InputType::MouseUp;
    // One press or release per frame, and nothing after it moves the mouse away from it.
    if (buttonChanged && (isButton || e.type == InputType::MouseMove)) break;
    switch (e.type) {
      case InputType::MouseMove:
        io.MousePos = ImVec2(float(e.x), float(e.y));
        break;
      case InputType::MouseDown:
      case InputType::MouseUp:
        io.MousePos = ImVec2(float(e.x), float(e.y));
        if (e.button >= 0 && e.button < 5) io.MouseDown[e.button] = e.type == InputType::MouseDown;
        (e.type == InputType::MouseUp ? m_lastReleaseNs : m_lastPressNs) = e.timeNs;
        buttonChanged = true;
        break;
      case InputType::Scroll:
        io.MouseWheel += float(e.y);
        break;
      case InputType::FocusLost:
        // Keys held when the window loses focus never report their release.
        for (bool& down : io.MouseDown) down = false;
        break;
      default:
        break;
    }
    m_frameEvents.push_back(e);
    m_pending.pop_front();
  }
  const std::int64_t elapsed = m_lastFrameNs ? nowNs - m_lastFrameNs : 16'666'667;
  io.DeltaTime = float(std::clamp<double>(double(elapsed) / 1e9, 1e-4, 1.0));
  m_lastFrameNs = nowNs;
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
  m_inFrame = true;
}

void Ui::render() {
  ImGui::SetCurrentContext(m_context);
  ImGui::Render();
  m_inFrame = false;
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

}  // namespace apparatus::experiments
