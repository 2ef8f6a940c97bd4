#include "core/progress.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unistd.h>

namespace apparatus::core {

static ProgressStyle resolveStyle(ProgressStyle requested) {
  if (requested != ProgressStyle::Auto) return requested;
  if (const char* env = std::getenv("APPARATUS_PROGRESS")) {
    if (std::strcmp(env, "off") == 0) return ProgressStyle::Off;
    if (std::strcmp(env, "plain") == 0) return ProgressStyle::Plain;
    if (std::strcmp(env, "tty") == 0) return ProgressStyle::Terminal;
  }
  if (const char* ci = std::getenv("CI"); ci && std::strcmp(ci, "true") == 0)
    return ProgressStyle::Plain;
  return ::isatty(STDERR_FILENO) ? ProgressStyle::Terminal : ProgressStyle::Plain;
}

std::string formatDuration(double seconds) {
  if (!(seconds >= 0) || seconds > 1e8) return "?";
  if (seconds < 60) return fmt::format("{:.0f} s", seconds);
  const long s = std::lround(seconds);
  if (s < 3600) return fmt::format("{}:{:02}", s / 60, s % 60);
  return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
}

Progress::Progress(std::string label, std::int64_t total, std::string unit, ProgressStyle style)
    : m_label(std::move(label)),
      m_unit(std::move(unit)),
      m_total(total),
      m_style(resolveStyle(style)),
      m_start(std::chrono::steady_clock::now()),
      m_lastDraw(m_start) {
  if (m_style == ProgressStyle::Plain)
    std::fprintf(stderr, "%s: %lld %s\n", m_label.c_str(), static_cast<long long>(m_total),
                 m_unit.c_str());
  else if (m_style == ProgressStyle::Terminal) {
    std::lock_guard lock(m_mutex);
    drawLocked(false);
  }
}

Progress::~Progress() { finish(); }

double Progress::elapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
}

void Progress::setNote(std::string note) {
  std::lock_guard lock(m_mutex);
  m_note = std::move(note);
}

void Progress::advance(std::int64_t count) {
  std::lock_guard lock(m_mutex);
  m_done += count;
  if (m_style == ProgressStyle::Terminal) {
    auto now = std::chrono::steady_clock::now();
    if (now - m_lastDraw > std::chrono::milliseconds(100) || m_done >= m_total) {
      m_lastDraw = now;
      drawLocked(false);
    }
  } else if (m_style == ProgressStyle::Plain && m_total > 0) {
    int tenth = int(10 * m_done / m_total);
    if (tenth > m_lastTenth && m_done < m_total) {
      m_lastTenth = tenth;
      drawLocked(false);
    }
  }
}

void Progress::drawLocked(bool final) {
  double elapsed = elapsedSeconds();
  double rate = elapsed > 0 ? m_done / elapsed : 0;
  std::string line;
  if (final) {
    line = fmt::format("{}: {} {} in {} ({:.3g} {}/s)", m_label, m_done, m_unit,
                       formatDuration(elapsed), rate, m_unit);
  } else {
    double eta = rate > 0 ? (m_total - m_done) / rate : -1;
    line = fmt::format("{}: {}/{} {} ({:.3g}/s, ETA {})", m_label, m_done, m_total, m_unit, rate,
                       m_done > 0 ? formatDuration(eta) : "?");
  }
  if (m_style == ProgressStyle::Terminal) {
    if (!final && !m_note.empty()) line += "  " + m_note;
    if (line.size() > 110) line.resize(110);
    std::fprintf(stderr, "\r\033[K%s%s", line.c_str(), final ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

void Progress::finish() {
  std::lock_guard lock(m_mutex);
  if (m_finished) return;
  m_finished = true;
  if (m_style != ProgressStyle::Off) drawLocked(true);
}

}  // namespace apparatus::core
