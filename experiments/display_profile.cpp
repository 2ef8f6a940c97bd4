#include "experiments/display_profile.hpp"

#include "core/color.hpp"
#include "core/error.hpp"
#include "core/file_io.hpp"
#include "experiments/yaml_checks.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace apparatus::experiments {

namespace {

constexpr std::size_t kMaxProfileBytes = 1 << 20;
constexpr int kMaxLutEntries = 4096;

class ProfileParser : YamlChecks {
 public:
  explicit ProfileParser(std::string file) : YamlChecks(std::move(file), "display-profile") {}

  double number(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) fail(node, "type", fmt::format("{} must be a number", what));
    try {
      double value = node.as<double>();
      if (!std::isfinite(value)) throw YAML::BadConversion(node.Mark());
      return value;
    } catch (const YAML::BadConversion&) {
      fail(node, "type", fmt::format("{} must be a number, not '{}'", what, node.Scalar()));
    }
  }

  double numberIn(const YAML::Node& node, const std::string& what, double lo, double hi,
                  bool openLow = false) const {
    double value = number(node, what);
    if (value > hi || value < lo || (openLow && value == lo)) {
      fail(node, "range",
           fmt::format("{} is {} but must be in {}{}, {}]", what, value, openLow ? "(" : "[", lo,
                       hi));
    }
    return value;
  }

  int integerIn(const YAML::Node& node, const std::string& what, int lo, int hi) const {
    double value = number(node, what);
    if (value != std::floor(value))
      fail(node, "type", fmt::format("{} must be a whole number", what));
    if (value < lo || value > hi)
      fail(node, "range", fmt::format("{} is {} but must be in [{}, {}]", what, value, lo, hi));
    return int(value);
  }

  std::vector<double> numberList(const YAML::Node& node, const std::string& what) const {
    if (!node.IsSequence()) fail(node, "type", fmt::format("{} must be a list of numbers", what));
    if (node.size() > std::size_t(kMaxLutEntries))
      fail(node, "range",
           fmt::format("{} has {} entries; at most {} are accepted", what, node.size(),
                       kMaxLutEntries));
    std::vector<double> values;
    for (std::size_t i = 0; i < node.size(); ++i)
      values.push_back(number(node[i], fmt::format("{}[{}]", what, i)));
    return values;
  }

  void strictlyIncreasing(const YAML::Node& list, const std::vector<double>& values,
                          const std::string& what, const std::string& hint) const {
    for (std::size_t i = 1; i < values.size(); ++i) {
      if (values[i] <= values[i - 1]) {
        fail(list[i], "not-monotonic",
             fmt::format("{}[{}] = {} is not above the previous entry ({}); the response must "
                         "increase strictly for its inverse to exist",
                         what, i, values[i], values[i - 1]),
             hint);
      }
    }
  }

  DisplayProfile parse(const std::string& text) {
    const YAML::Node root = load(text, "check the indentation and the brackets near this place",
                                 "display profile", "see docs/display.md for a complete example");
    requireMap(root, "a display profile");
    checkKeys(root, "at the top level",
              {"display_profile", "name", "measured", "notes", "screen", "viewing_distance_cm",
               "white_cd_m2", "black_cd_m2", "background", "bit_depth", "response"});

    DisplayProfile profile;
    profile.sourceFile = file();
    profile.measured = true;
    profile.name = "";

    if (!root["display_profile"])
      fail(root, "missing-key", "the key 'display_profile' (the format version) is missing",
           "add 'display_profile: 1' as the first line");
    int version = integerIn(root["display_profile"], "display_profile", 1, 1000000);
    if (version != DisplayProfile::kFormatVersion)
      fail(root["display_profile"], "version",
           fmt::format("format version {} is not supported (this apparatus reads version {})",
                       version, DisplayProfile::kFormatVersion));

    if (auto node = root["name"]) {
      if (!node.IsScalar()) fail(node, "type", "name must be a text");
      profile.name = node.Scalar();
    }
    if (profile.name.empty()) profile.name = std::filesystem::path(file()).stem().string();

    parseScreen(root, profile);

    if (auto node = root["viewing_distance_cm"])
      profile.viewingDistanceCm = numberIn(node, "viewing_distance_cm", 0, 10000, true);
    if (auto node = root["white_cd_m2"])
      profile.whiteCdM2 = numberIn(node, "white_cd_m2", 0, 100000, true);
    if (auto node = root["black_cd_m2"]) {
      profile.blackCdM2 = numberIn(node, "black_cd_m2", 0, 100000);
      if (profile.blackCdM2 >= profile.whiteCdM2)
        fail(node, "range",
             fmt::format("black_cd_m2 ({}) must be below white_cd_m2 ({})", profile.blackCdM2,
                         profile.whiteCdM2));
    }
    if (auto node = root["background"]) profile.background = numberIn(node, "background", 0, 1);
    if (auto node = root["bit_depth"]) {
      profile.bitDepth = integerIn(node, "bit_depth", 1, 16);
      if (profile.bitDepth != 8 && profile.bitDepth != 10)
        fail(node, "range", fmt::format("bit_depth is {} but must be 8 or 10", profile.bitDepth));
    }

    parseResponse(root, profile);
    return profile;
  }

  void parseScreen(const YAML::Node& root, DisplayProfile& profile) {
    YAML::Node screen = root["screen"];
    if (!screen)
      fail(root, "missing-key", "the 'screen' block is missing",
           "add 'screen: {width_cm: W, resolution: [X, Y]}' with the picture's visible width");
    requireMap(screen, "screen");
    checkKeys(screen, "in 'screen'", {"width_cm", "resolution", "refresh_hz"});
    if (!screen["width_cm"])
      fail(screen, "missing-key", "screen.width_cm is missing",
           "measure the visible width of the picture (not the bezel) in cm");
    profile.screenWidthCm = numberIn(screen["width_cm"], "screen.width_cm", 0, 1000, true);
    YAML::Node resolution = screen["resolution"];
    if (!resolution)
      fail(screen, "missing-key", "screen.resolution is missing", "add 'resolution: [1920, 1080]'");
    if (!resolution.IsSequence() || resolution.size() != 2)
      fail(resolution, "type",
           "screen.resolution must be a list of two whole numbers [width, height]");
    profile.resolutionX = integerIn(resolution[0], "screen.resolution[0]", 1, 16384);
    profile.resolutionY = integerIn(resolution[1], "screen.resolution[1]", 1, 16384);
    if (auto node = screen["refresh_hz"])
      profile.refreshHz = numberIn(node, "screen.refresh_hz", 0, 1000);
  }

  void parseResponse(const YAML::Node& root, DisplayProfile& profile) {
    YAML::Node response = root["response"];
    if (!response)
      fail(root, "missing-key", "the 'response' block is missing",
           "add 'response: {model: gamma, gamma: 2.2}' or a measured lookup table "
           "(docs/display.md)");
    requireMap(response, "response");
    YAML::Node model = response["model"];
    if (!model)
      fail(response, "missing-key", "response.model is missing", "use gamma, lut or srgb");
    if (!model.IsScalar()) fail(model, "type", "response.model must be gamma, lut or srgb");
    const std::string kind = model.Scalar();
    if (kind == "srgb") {
      checkKeys(response, "in 'response' (model srgb)", {"model"});
      profile.model = ResponseModel::Srgb;
    } else if (kind == "gamma") {
      checkKeys(response, "in 'response' (model gamma)", {"model", "gamma"});
      profile.model = ResponseModel::Gamma;
      YAML::Node gamma = response["gamma"];
      if (!gamma)
        fail(response, "missing-key", "response.gamma is missing", "add 'gamma: 2.2' or [r, g, b]");
      if (gamma.IsSequence()) {
        if (gamma.size() != 3)
          fail(gamma, "type", "response.gamma must be one number or three [r, g, b]");
        for (int c = 0; c < 3; ++c)
          profile.gamma[c] = numberIn(gamma[c], fmt::format("response.gamma[{}]", c), 0.2, 5);
      } else {
        double g = numberIn(gamma, "response.gamma", 0.2, 5);
        profile.gamma = {g, g, g};
      }
    } else if (kind == "lut") {
      checkKeys(response, "in 'response' (model lut)",
                {"model", "code", "gray", "red", "green", "blue"});
      profile.model = ResponseModel::Lut;
      parseLut(response, profile);
    } else {
      fail(model, "unknown-model", fmt::format("unknown response model '{}'", kind),
           "use gamma (a power law per channel), lut (measured values) or srgb (nominal)");
    }
  }

  void parseLut(const YAML::Node& response, DisplayProfile& profile) {
    YAML::Node codeNode = response["code"];
    if (!codeNode)
      fail(response, "missing-key", "response.code is missing",
           "list the code values you measured, e.g. code: [0, 32, 64, ..., 255]");
    std::vector<double> code = numberList(codeNode, "response.code");
    const double maxCode = std::pow(2.0, profile.bitDepth) - 1;
    if (code.size() < 3)
      fail(codeNode, "too-few",
           fmt::format("response.code has {} entries; measure at least 3 "
                       "(9 or 17 are usual)",
                       code.size()));
    for (std::size_t i = 0; i < code.size(); ++i) {
      if (code[i] < 0 || code[i] > maxCode || code[i] != std::floor(code[i]))
        fail(codeNode[i], "range",
             fmt::format("response.code[{}] = {} is not a whole code value in [0, {}] "
                         "(bit_depth {})",
                         i, code[i], maxCode, profile.bitDepth));
    }
    strictlyIncreasing(codeNode, code, "response.code", "list code values in increasing order");
    if (code.front() != 0 || code.back() != maxCode)
      fail(codeNode, "range",
           fmt::format("response.code must start at 0 and end at {} (the black and white "
                       "measurements normalise the table); it runs from {} to {}",
                       maxCode, code.front(), code.back()));

    const bool hasGray = bool(response["gray"]);
    const bool hasRgb = response["red"] || response["green"] || response["blue"];
    if (hasGray == bool(hasRgb))
      fail(response, hasGray ? "ambiguous" : "missing-key",
           hasGray ? "give either 'gray' or 'red', 'green' and 'blue', not both"
                   : "the measured luminance is missing",
           "add 'gray: [...]' (the gray ramp) or 'red:', 'green:', 'blue:' (each gun alone)");
    const char* names[3] = {"red", "green", "blue"};
    for (int c = 0; c < 3; ++c) {
      std::string key = hasGray ? "gray" : names[c];
      YAML::Node node = response[key];
      if (!node)
        fail(response, "missing-key", fmt::format("response.{} is missing", key),
             "give red, green and blue, each as long as response.code");
      std::vector<double> luminance = numberList(node, "response." + key);
      if (luminance.size() != code.size())
        fail(node, "length",
             fmt::format("response.{} has {} values but response.code has {}", key,
                         luminance.size(), code.size()),
             "give one measurement per code value");
      for (std::size_t i = 0; i < luminance.size(); ++i)
        if (luminance[i] < 0)
          fail(node[i], "range",
               fmt::format("response.{}[{}] = {} is negative", key, i, luminance[i]));
      strictlyIncreasing(node, luminance, "response." + key,
                         "re-measure this step; a flat or falling step usually means the "
                         "photometer was not settled or the screen's dynamic contrast was on");
      profile.lut[c].code = code;
      profile.lut[c].luminance = luminance;
    }
  }

};

}  // namespace

double DisplayProfile::degreesToPixels(double degrees, double distanceCm) const {
  double d = distanceCm > 0 ? distanceCm : viewingDistanceCm;
  double sizeCm = 2.0 * d * std::tan(degrees * std::numbers::pi / 360.0);
  return sizeCm * pixelsPerCm();
}

double DisplayProfile::response(int channel, double code) const {
  APPARATUS_CHECK(channel >= 0 && channel < 3);
  code = std::clamp(code, 0.0, 1.0);
  switch (model) {
    case ResponseModel::Srgb:
      return core::srgbToLinear(code);
    case ResponseModel::Gamma:
      return std::pow(code, gamma[channel]);
    case ResponseModel::Lut: {
      const ChannelLut& table = lut[channel];
      const double maxCode = std::pow(2.0, bitDepth) - 1;
      double c = code * maxCode;
      auto it = std::upper_bound(table.code.begin(), table.code.end(), c);
      std::size_t hi = std::clamp<std::size_t>(it - table.code.begin(), 1, table.code.size() - 1);
      std::size_t lo = hi - 1;
      double t = (c - table.code[lo]) / (table.code[hi] - table.code[lo]);
      double l = table.luminance[lo] + t * (table.luminance[hi] - table.luminance[lo]);
      return (l - table.luminance.front()) / (table.luminance.back() - table.luminance.front());
    }
  }
  return code;
}

double DisplayProfile::encode(int channel, double linear) const {
  APPARATUS_CHECK(channel >= 0 && channel < 3);
  linear = std::clamp(linear, 0.0, 1.0);
  switch (model) {
    case ResponseModel::Srgb:
      return core::linearToSrgb(linear);
    case ResponseModel::Gamma:
      return std::pow(linear, 1.0 / gamma[channel]);
    case ResponseModel::Lut: {
      const ChannelLut& table = lut[channel];
      const double lo = table.luminance.front(), hi = table.luminance.back();
      const double target = lo + linear * (hi - lo);
      auto it = std::lower_bound(table.luminance.begin(), table.luminance.end(), target);
      std::size_t b =
          std::clamp<std::size_t>(it - table.luminance.begin(), 1, table.luminance.size() - 1);
      std::size_t a = b - 1;
      double t = (target - table.luminance[a]) / (table.luminance[b] - table.luminance[a]);
      double c = table.code[a] + t * (table.code[b] - table.code[a]);
      return c / (std::pow(2.0, bitDepth) - 1);
    }
  }
  return linear;
}

std::vector<float> DisplayProfile::inverseTable(int channel, int entries) const {
  APPARATUS_CHECK_GE(entries, 2);
  std::vector<float> table(entries);
  for (int i = 0; i < entries; ++i) {
    double u = double(i) / (entries - 1);
    table[i] = float(encode(channel, u * u));
  }
  return table;
}

DisplayProfile defaultDisplayProfile() {
  return DisplayProfile{};
}

DisplayProfile parseDisplayProfile(const std::string& text, const std::string& fileName) {
  return ProfileParser(fileName).parse(text);
}

DisplayProfile loadDisplayProfile(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw core::Error("display-profile.not-found", "the display profile does not exist",
                      {file.string(), 0, 0},
                      "give the path of a profile YAML file (docs/display.md shows one)");
  return parseDisplayProfile(core::readFile(file, kMaxProfileBytes), file.string());
}

nlohmann::json toJson(const DisplayProfile& p) {
  nlohmann::json j;
  j["format"] = DisplayProfile::kFormatVersion;
  j["name"] = p.name;
  j["source_file"] = p.sourceFile;
  j["measured"] = p.measured;
  j["screen"] = {{"width_cm", p.screenWidthCm},
                 {"resolution", {p.resolutionX, p.resolutionY}},
                 {"refresh_hz", p.refreshHz}};
  j["viewing_distance_cm"] = p.viewingDistanceCm;
  j["white_cd_m2"] = p.whiteCdM2;
  j["black_cd_m2"] = p.blackCdM2;
  j["background"] = p.background;
  j["bit_depth"] = p.bitDepth;
  nlohmann::json response;
  switch (p.model) {
    case ResponseModel::Srgb:
      response["model"] = "srgb";
      break;
    case ResponseModel::Gamma:
      response["model"] = "gamma";
      response["gamma"] = p.gamma;
      break;
    case ResponseModel::Lut:
      response["model"] = "lut";
      response["code"] = p.lut[0].code;
      response["red"] = p.lut[0].luminance;
      response["green"] = p.lut[1].luminance;
      response["blue"] = p.lut[2].luminance;
      break;
  }
  j["response"] = response;
  return j;
}

}  // namespace apparatus::experiments
