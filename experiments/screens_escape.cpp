#include "experiments/screens_escape.hpp"

#include "experiments/screens_widgets.hpp"

#include <algorithm>

namespace apparatus::experiments {

namespace {

bool opens(const InputEvent& e) {
  return (e.type == InputType::KeyDown && e.key == key::kEscape) ||
         e.type == InputType::CloseRequested;
}

}  // namespace

std::vector<InputEvent> EscapeDialog::passThrough(const std::vector<InputEvent>& events) const {
  if (m_open) return {};
  std::vector<InputEvent> out;
  for (const InputEvent& e : events) {
    if (opens(e)) break;  // what follows the Escape belongs to the dialog
    out.push_back(e);
  }
  return out;
}

EscapeDialog::Result EscapeDialog::frame(const Ui& ui, const std::vector<InputEvent>& events) {
  Result result = Result::None;
  for (const InputEvent& e : events) {
    if (!m_open) {
      if (opens(e)) {
        // What follows the Escape in this frame came before the dialog was shown: it answers
        // nothing (from the flip that shows the dialog, the presenter takes input again).
        m_open = true;
        result = Result::Opened;
        break;
      }
      continue;
    }
    if (e.type != InputType::KeyDown) continue;
    if (e.key == 'Y') {
      m_open = false;
      return Result::Confirmed;
    }
    if (e.key == 'N' || e.key == key::kEscape) {
      m_open = false;
      return Result::Cancelled;
    }
  }
  if (!m_open) return result;

  const UiPalette& p = ui.palette();
  const float w = float(ui.width()), h = float(ui.height()), f = ui.bodyPx();
  const std::string title = "End the session now?";
  const std::string body = "Your answers so far are saved.";
  const std::string hint = "Y: end the session      N or Esc: continue";
  const ImVec2 continueSize = screenButtonSize(ui, "Continue");
  const ImVec2 endSize = screenButtonSize(ui, "End session");
  const float panelW = std::min(w - 2 * f, std::max(28 * f, continueSize.x + endSize.x + 4 * f));
  const float panelH = 9.5f * f;
  const ImVec2 panel0((w - panelW) / 2, (h - panelH) / 2);
  const ImVec2 panel1(panel0.x + panelW, panel0.y + panelH);

  // The dialog draws into its own window on top of the screen so its buttons take the clicks.
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(w, h));
  ImGui::SetNextWindowFocus();
  ImGui::Begin("##escape", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBackground |
                   ImGuiWindowFlags_NoNav);
  ImDrawList* windowDraw = ImGui::GetWindowDrawList();
  windowDraw->AddRectFilled(ImVec2(0, 0), ImVec2(w, h), p.overlay);
  windowDraw->AddRectFilled(panel0, panel1, p.panel, 12.0f);
  windowDraw->AddRect(panel0, panel1, p.track, 12.0f, 0, 2.0f);
  drawTextCentred(ui.title(), w / 2, panel0.y + 1.0f * f, p.text, title);
  drawTextCentred(ui.body(), w / 2, panel0.y + 3.0f * f, p.text, body);
  const float buttonsY = panel0.y + 5.0f * f;
  const float gap = 2 * f;
  const float x0 = w / 2 - (continueSize.x + endSize.x + gap) / 2;
  const ImVec2 continuePos(x0, buttonsY), endPos(x0 + continueSize.x + gap, buttonsY);
  const bool continueClicked =
      screenButton(ui, "##escape-continue", continuePos, continueSize, "Continue", true);
  const bool endClicked = screenButton(ui, "##escape-end", endPos, endSize, "End session", true);
  drawTextCentred(ui.small(), w / 2, panel0.y + 7.7f * f, p.textMuted, hint);
  ImGui::End();

  m_continue = {"confirm-continue", continuePos.x,  continuePos.y,
                continueSize.x,     continueSize.y, true};
  m_end = {"confirm-end", endPos.x, endPos.y, endSize.x, endSize.y, true};
  if (endClicked) {
    m_open = false;
    return Result::Confirmed;
  }
  if (continueClicked) {
    m_open = false;
    return Result::Cancelled;
  }
  return result;
}

void EscapeDialog::addToLayout(ScreenLayout& layout) const {
  if (!m_open) return;
  layout.screen = "confirm-escape";
  layout.acceptsInput = true;
  layout.boxes = {m_continue, m_end};
}

}  // namespace apparatus::experiments
