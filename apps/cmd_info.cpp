// apparatus info FILE...: what an EXR or PNG holds (size, channels, depth, metadata).
#include "apps/commands.hpp"
#include "core/image_io.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <memory>

namespace apparatus::apps {

namespace {

void printInfo(const std::string& file, const core::ImageInfo& info) {
  fmt::print("{}\n", file);
  fmt::print("  format:      {}\n", info.format == "exr" ? "OpenEXR" : "PNG");
  fmt::print("  size:        {} x {}\n", info.width, info.height);
  if (!info.colorType.empty()) fmt::print("  color type:  {}\n", info.colorType);
  fmt::print("  bit depth:   {}\n", info.bitDepth);
  fmt::print("  compression: {}\n", info.compression);
  fmt::print("  channels:    {}\n", info.channels.size());
  for (const auto& c : info.channels) fmt::print("    {:<12} {}\n", c.name, c.type);
  if (!info.attributes.empty()) {
    fmt::print("  metadata:\n");
    for (const auto& [key, value] : info.attributes) fmt::print("    {}: {}\n", key, value);
  }
}

nlohmann::json toJson(const std::string& file, const core::ImageInfo& info) {
  nlohmann::json channels = nlohmann::json::array();
  for (const auto& c : info.channels) channels.push_back({{"name", c.name}, {"type", c.type}});
  return {{"file", file},           {"format", info.format},         {"width", info.width},
          {"height", info.height},  {"bit_depth", info.bitDepth},    {"color_type", info.colorType},
          {"compression", info.compression}, {"channels", channels}, {"metadata", info.attributes}};
}

}  // namespace

void addInfoCommand(CLI::App& app) {
  struct Options {
    std::vector<std::string> files;
    bool json = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd =
      app.add_subcommand("info", "Print an EXR's or PNG's size, channels, bit depth and metadata");
  cmd->add_option("FILE", options->files, "Images to describe")->required();
  cmd->add_flag("--json", options->json, "Print JSON instead of text");
  cmd->footer(
      "Example:\n  apparatus info out/stimuli/alpha_w-0.2_ratio_n-0.833-3f2a/frame-000.exr");
  cmd->callback([options] {
    nlohmann::json all = nlohmann::json::array();
    for (const auto& file : options->files) {
      core::ImageInfo info = core::probeImage(file);
      // Decoding every pixel is what proves the file is whole; a header alone can look fine.
      (void)core::readImage(file, false);
      if (options->json) all.push_back(toJson(file, info));
      else printInfo(file, info);
    }
    if (options->json) fmt::print("{}\n", all.dump(2));
  });
}

}  // namespace apparatus::apps
