#include "materials/scratch_profile.hpp"

#include "core/error.hpp"
#include "core/file_io.hpp"
#include "core/sha256.hpp"
#include "core/vec.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>

namespace apparatus::materials {
namespace {

constexpr int kMaxPoints = 100000;

[[noreturn]] void badParameter(const std::string& what, const std::string& hint) {
  throw core::Error("material.bad-parameter", what, {}, hint);
}

void checkWidthDepth(const char* kind, double widthUm, double depthUm) {
  if (!(widthUm > 0) || !std::isfinite(widthUm))
    badParameter(fmt::format("a {} scratch needs a width > 0 um, not {}", kind, widthUm),
                 "give width_um in (0, 1000]");
  if (!(depthUm > 0) || !std::isfinite(depthUm))
    badParameter(fmt::format("a {} scratch needs a depth > 0 um, not {}", kind, depthUm),
                 "give depth_um in (0, 1000]");
}

std::string formatUm(double v) {
  return fmt::format("{:g}", v);
}

}  // namespace

double ScratchProfile::depthUm() const {
  double deepest = 0;
  for (double v : z) deepest = std::min(deepest, v);
  return -deepest * widthUm;
}

ScratchProfile vGrooveProfile(double widthUm, double depthUm) {
  checkWidthDepth("v-groove", widthUm, depthUm);
  ScratchProfile p;
  p.widthUm = widthUm;
  p.x = {-0.5, 0.0, 0.5};
  p.z = {0.0, -depthUm / widthUm, 0.0};
  p.name = fmt::format("v-groove {} x {} um", formatUm(widthUm), formatUm(depthUm));
  return p;
}

double vGrooveDepthForOpening(double widthUm, double openingDeg) {
  if (!(openingDeg >= 10 && openingDeg <= 178))
    badParameter(fmt::format("a v-groove opening of {} degrees is outside [10, 178]", openingDeg),
                 "use an opening angle in [10, 178], or 0 to take it from width and depth");
  return 0.5 * widthUm / std::tan(openingDeg * core::kPi / 360.0);
}

ScratchProfile roundedProfile(double widthUm, double depthUm, int segments) {
  checkWidthDepth("rounded", widthUm, depthUm);
  APPARATUS_CHECK(segments >= 2 && segments <= kMaxPoints);
  if (depthUm > 0.5 * widthUm * (1 + 1e-12))
    badParameter(fmt::format("a rounded scratch {} um wide cannot be {} um deep", formatUm(widthUm),
                             formatUm(depthUm)),
                 "a circular groove is at most half as deep as it is wide; lower depth_um or use "
                 "a gaussian profile");
  // Circle through (±1/2, 0) and (0, -d): centre (0, R - d), R = (1/4 + d^2) / (2 d).
  const double d = std::min(0.5, depthUm / widthUm);
  const double radius = (0.25 + d * d) / (2 * d);
  const double centre = radius - d;
  ScratchProfile p;
  p.widthUm = widthUm;
  for (int i = 0; i <= segments; ++i) {
    double x = -0.5 + double(i) / segments;
    double z = centre - std::sqrt(std::max(0.0, radius * radius - x * x));
    p.x.push_back(x);
    p.z.push_back(std::min(0.0, z));
  }
  p.z.front() = p.z.back() = 0;
  p.name = fmt::format("rounded {} x {} um", formatUm(widthUm), formatUm(depthUm));
  return p;
}

ScratchProfile gaussianProfile(double widthUm, double depthUm, int segments) {
  checkWidthDepth("gaussian", widthUm, depthUm);
  APPARATUS_CHECK(segments >= 2 && segments <= kMaxPoints);
  const double d = depthUm / widthUm, s = 1.0 / 6.0;
  const double edge = std::exp(-0.25 / (2 * s * s));
  ScratchProfile p;
  p.widthUm = widthUm;
  for (int i = 0; i <= segments; ++i) {
    double x = -0.5 + double(i) / segments;
    double g = std::exp(-x * x / (2 * s * s));
    p.x.push_back(x);
    p.z.push_back(-d * (g - edge) / (1 - edge));
  }
  p.z.front() = p.z.back() = 0;
  p.name = fmt::format("gaussian {} x {} um", formatUm(widthUm), formatUm(depthUm));
  return p;
}

ScratchProfile flatProfile(double widthUm) {
  if (!(widthUm > 0)) badParameter("a flat profile needs a width > 0", "give a width in um");
  ScratchProfile p;
  p.widthUm = widthUm;
  p.x = {-0.5, 0.5};
  p.z = {0.0, 0.0};
  p.name = fmt::format("flat {} um", formatUm(widthUm));
  return p;
}

ScratchProfile profileFromPolyline(const std::vector<double>& xUm, const std::vector<double>& zUm,
                                   std::string name) {
  APPARATUS_CHECK_EQ(xUm.size(), zUm.size());
  if (xUm.size() < 2) badParameter("a scratch profile needs at least two points", "");
  const double x0 = xUm.front(), x1 = xUm.back(), width = x1 - x0;
  if (!(width > 0)) badParameter("a scratch profile must span a positive width", "");
  ScratchProfile p;
  p.widthUm = width;
  p.name = std::move(name);
  for (std::size_t i = 0; i < xUm.size(); ++i) {
    double t = (xUm[i] - x0) / width;
    double level = zUm.front() + t * (zUm.back() - zUm.front());
    p.x.push_back(t - 0.5);
    p.z.push_back(std::min(0.0, (zUm[i] - level) / width));
  }
  p.x.front() = -0.5;
  p.x.back() = 0.5;
  p.z.front() = p.z.back() = 0;
  return p;
}

ScratchProfile loadMeasuredProfile(const std::filesystem::path& csv) {
  const std::string text = core::readFile(csv, std::size_t(16) << 20);
  std::vector<double> xs, zs;
  const std::string file = csv.string();
  auto fail = [&](int line, const std::string& what, const std::string& hint) {
    throw core::Error("profile.bad-file", what, core::FileLoc{file, line, 0}, hint);
  };
  int lineNo = 0;
  bool headerSeen = false;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t') c = ' ';
    double values[2];
    int count = 0;
    const char* p = line.data();
    const char* stop = line.data() + line.size();
    bool numeric = true;
    while (p < stop) {
      while (p < stop && *p == ' ') ++p;
      if (p >= stop) break;
      double v;
      auto [next, ec] = std::from_chars(p, stop, v);
      if (ec != std::errc() || (next < stop && *next != ' ')) {
        numeric = false;
        break;
      }
      if (count < 2) values[count] = v;
      ++count;
      p = next;
    }
    if (!numeric) {
      if (!headerSeen && xs.empty()) {
        headerSeen = true;
        continue;
      }
      fail(lineNo, fmt::format("'{}' is not a pair of numbers", line),
           "write one 'x_um, z_um' pair per line");
    }
    if (count != 2)
      fail(lineNo, fmt::format("expected 2 numbers (x_um, z_um), found {}", count),
           "write one 'x_um, z_um' pair per line");
    if (!std::isfinite(values[0]) || !std::isfinite(values[1]))
      fail(lineNo, "a coordinate is not finite", "");
    if (!xs.empty() && !(values[0] > xs.back()))
      fail(lineNo, fmt::format("x = {} does not increase (previous x = {})", values[0], xs.back()),
           "sort the profile by x and remove repeated x values");
    if (int(xs.size()) >= kMaxPoints)
      fail(lineNo, fmt::format("more than {} points", kMaxPoints), "resample the profile");
    xs.push_back(values[0]);
    zs.push_back(values[1]);
  }
  if (xs.size() < 3)
    fail(0, fmt::format("a measured profile needs at least 3 points, found {}", xs.size()),
         "write one 'x_um, z_um' pair per line across the whole scratch");
  const double width = xs.back() - xs.front();
  if (width > 10000)
    fail(0,
         fmt::format("the profile is {} um wide; scratches wider than 1 cm are not supported",
                     width),
         "check that the file is in micrometres");
  ScratchProfile p = profileFromPolyline(xs, zs, "measured " + csv.filename().string());
  double deepest = *std::min_element(p.z.begin(), p.z.end());
  if (!(deepest < 0))
    fail(0, "the profile has no point below the line joining its ends",
         "check the sign of z: depths below the surface are negative");
  return p;
}

std::string profileShapeHash(const ScratchProfile& profile) {
  std::string bytes = "scratch-profile/1";
  for (std::size_t i = 0; i < profile.x.size(); ++i)
    bytes += fmt::format(";{:.17g},{:.17g}", profile.x[i], profile.z[i]);
  return core::sha256Hex(bytes);
}

}  // namespace apparatus::materials
