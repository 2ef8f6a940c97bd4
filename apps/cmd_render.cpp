// apparatus render PROTOCOL --stimulus ID -o OUT.exr: one frame of one stimulus, for a quick look.
#include "apps/commands.hpp"
#include "core/error.hpp"
#include "core/exr_io.hpp"
#include "core/png_io.hpp"
#include "core/rng.hpp"
#include "protocols/stimulus_spec.hpp"
#include "stimuli/generate.hpp"
#include "stimuli/scene_mapping.hpp"
#include "stimuli/synthesize.hpp"
#include "renderer/probe_table_cache.hpp"
#include "renderer/render.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>

namespace apparatus::apps {

void addRenderCommand(CLI::App& app) {
  struct Options {
    std::string protocol, stimulus, out, size, probeTable;
    int frame = 0, spp = 0, threads = 0;
    bool allowOutside = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "render", "Render one frame of one stimulus to EXR (and a tone-mapped PNG beside it)");
  cmd->add_option("PROTOCOL", o->protocol, "Protocol file (YAML)")->required();
  cmd->add_option("--stimulus,-s", o->stimulus,
                  "Stimulus id (see `apparatus expand`), or its index")
      ->required();
  cmd->add_option("--frame,-f", o->frame, "Animation frame")->check(CLI::NonNegativeNumber);
  cmd->add_option("--out,-o", o->out, "Output EXR file")->required();
  cmd->add_option("--size", o->size, "Override the size, WxH (e.g. 256x256)");
  cmd->add_option("--spp", o->spp, "Fixed samples per pixel instead of the noise target")
      ->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--threads", o->threads, "Render threads (default: all cores)");
  cmd->add_option("--probe-table", o->probeTable,
                  "Override the protocol's render.probe_table: auto, on or off")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  cmd->add_flag("--allow-outside-paths", o->allowOutside,
                "Let the protocol name files outside its folder and assets/");
  cmd->footer(
      "Example:\n  apparatus render protocols/hazy-gloss-rating.yaml --stimulus 0 --frame 12 "
      "--size 256x256 -o look.exr");
  cmd->callback([o] {
    protocols::LoadOptions load;
    load.allowOutsidePaths = o->allowOutside;
    protocols::Protocol protocol = protocols::load(o->protocol, load);
    auto specs = protocols::expand(protocol);
    const protocols::StimulusSpec* spec = nullptr;
    for (const auto& s : specs)
      if (s.id == o->stimulus) spec = &s;
    if (!spec && !o->stimulus.empty() &&
        o->stimulus.find_first_not_of("0123456789") == std::string::npos) {
      std::size_t i = std::stoul(o->stimulus);
      if (i < specs.size()) spec = &specs[i];
    }
    if (!spec)
      throw core::Error("cli.stimulus",
                        fmt::format("protocol {} has no stimulus '{}' ({} stimuli)", protocol.name,
                                    o->stimulus, specs.size()),
                        {}, fmt::format("list them with `apparatus expand {}`", o->protocol));
    if (spec->stimulus.source)
      throw core::Error("cli.stimulus",
                        fmt::format("stimulus {} is an external image, not a render", spec->id));
    protocols::StimulusParams params = spec->stimulus;
    if (!o->size.empty()) {
      int w = 0, h = 0;
      if (std::sscanf(o->size.c_str(), "%dx%d", &w, &h) != 2 || w < 8 || h < 8 || w > 8192 ||
          h > 8192)
        throw core::Error("cli.size",
                          fmt::format("--size '{}' is not WxH with sides in [8, 8192]", o->size));
      params.render.width = w;
      params.render.height = h;
    }
    stimuli::SetExposure exposure = stimuli::computeSetExposure(protocol, false);
    renderer::DisplayTransform display =
        stimuli::makeDisplayTransform(params.tonemap, exposure.exposure);
    // The same seed as `generate` uses, so without overrides this reproduces the set's frame.
    stimuli::SynthesisSettings synthesis;
    synthesis.exposure = exposure.exposure;
    synthesis.protocolSeed = protocol.seed;
    renderer::RenderSettings rs = stimuli::makeRenderSettings(
        params.render, display,
        core::deriveSeed(protocol.seed, "render/" + stimuli::renderKey(params, synthesis)), false);
    if (o->spp > 0) {
      rs.noiseTarget = 0;
      rs.minSpp = rs.maxSpp = o->spp;
    }
    if (!o->probeTable.empty())
      rs.probeTable = o->probeTable == "on"    ? renderer::ProbeTable::On
                      : o->probeTable == "off" ? renderer::ProbeTable::Off
                                               : renderer::ProbeTable::Auto;
    rs.threads = o->threads;
    rs.progressLabel = "render " + spec->id;
    renderer::Renderer renderer(stimuli::makeScene(params));
    if (o->frame >= renderer::animationFrameCount(renderer.scene().animation))
      throw core::Error("cli.frame",
                        fmt::format("stimulus {} has {} frames", spec->id,
                                    renderer::animationFrameCount(renderer.scene().animation)));
    // The set-up (the probe's reflection tables above all) is timed apart from the frame: it is
    // paid once per material, and read from the disk cache by later runs.
    renderer::validateSettings(rs);
    const auto cacheBefore = renderer::probe_table_cache::stats();
    const auto setupStart = std::chrono::steady_clock::now();
    renderer.prepareFor(rs);
    const double setupSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - setupStart).count();
    renderer::Film film = renderer.renderFrame(o->frame, rs);
    core::Image image =
        stimuli::applyManipulations(film.toImage(), params.manipulations, protocol.seed);
    image.attributes()["apparatus.stimulus_id"] = spec->id;
    image.attributes()["apparatus.params"] = spec->params.dump();
    std::filesystem::path out = o->out;
    core::writeExr(out, image);
    std::filesystem::path png = out;
    png.replace_extension(".png");
    core::PngWriteOptions pngOptions;
    pngOptions.encodeSrgb = false;
    pngOptions.tagSrgb = true;
    core::writePng(png, stimuli::toneMap(image, display), pngOptions);
    if (const std::string tables = renderer::probe_table_cache::describeSince(cacheBefore);
        !tables.empty())
      fmt::print("probe tables: {}\n", tables);
    renderer::RenderSettings withTable = rs;
    withTable.probeTable = renderer::ProbeTable::On;
    if (rs.probeTable == renderer::ProbeTable::Auto && !renderer.usesProbeTable(rs) &&
        renderer.usesProbeTable(withTable)) {
      const auto bar = renderer::Renderer::kAutoProbeTableSamples;
      const auto side = std::lround(std::sqrt(double(bar) / 16));
      fmt::print(
          "probe tables: not used at this size (auto needs a first pass of {} samples, {} x {} at "
          "16 spp); --probe-table on uses them, built once (a few CPU seconds a lobe), then read "
          "from the disk cache\n",
          bar, side, side);
    }
    fmt::print("{}: {} x {}, {:.1f} spp mean, noise {:.2f} code values, {:.1f} s (set-up {:.1f} s)"
               "\n",
               out.string(), film.width, film.height, film.stats.sppMean, film.stats.noiseMax,
               film.stats.seconds, setupSeconds);
    fmt::print("{}\n", png.string());
  });
}

}  // namespace apparatus::apps
