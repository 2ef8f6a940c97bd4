#include "stimuli/generate.hpp"

#include "core/error.hpp"
#include "core/exr_io.hpp"
#include "core/file_io.hpp"
#include "core/png_io.hpp"
#include "core/progress.hpp"
#include "core/rng.hpp"
#include "core/sha256.hpp"
#include "core/version.hpp"
#include "protocols/stimulus_spec.hpp"
#include "renderer/render.hpp"
#include "stimuli/contact_sheet.hpp"
#include "stimuli/scene_mapping.hpp"
#include "stimuli/shown_material.hpp"
#include "stimuli/synthesize.hpp"

#include <fmt/format.h>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include <signal.h>
#include <unistd.h>

namespace apparatus::stimuli {
namespace fs = std::filesystem;
namespace p = apparatus::protocols;
using nlohmann::json;

std::vector<int> assignShards(const std::vector<p::StimulusSpec>& specs, int count, bool preview) {
  APPARATUS_CHECK(count >= 1);
  std::vector<int> shardOf(specs.size(), 1);
  if (count == 1) return shardOf;
  // Render groups. The key is renderKey with a fixed exposure: the exposure is one value for
  // the whole set, so it cannot split a group, and the partition must be known before it is.
  SynthesisSettings keySettings;
  keySettings.preview = preview;
  struct Group {
    std::string key;
    double cost = 0;
    std::vector<std::size_t> members;
  };
  std::map<std::string, Group> groups;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const p::StimulusParams& params = specs[i].stimulus;
    const std::string key =
        params.source ? "source/" + specs[i].id : renderKey(params, keySettings);
    Group& g = groups[key];
    if (g.members.empty()) {
      g.key = key;
      g.cost = params.source ? 1.0
                             : double(posesToRender(params.animation, preview)) *
                                   params.render.width * params.render.height;
    }
    g.members.push_back(i);
  }
  std::vector<const Group*> order;
  for (const auto& [key, g] : groups) order.push_back(&g);
  std::sort(order.begin(), order.end(), [](const Group* a, const Group* b) {
    if (a->cost != b->cost) return a->cost > b->cost;
    const std::uint64_t ha = core::hash64(a->key), hb = core::hash64(b->key);
    if (ha != hb) return ha < hb;
    return a->key < b->key;
  });
  std::vector<double> load(std::size_t(count), 0.0);
  for (const Group* g : order) {
    const std::size_t best = std::size_t(std::min_element(load.begin(), load.end()) - load.begin());
    load[best] += g->cost;
    for (std::size_t i : g->members) shardOf[i] = int(best) + 1;
  }
  return shardOf;
}

static std::string utcNow() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// ---- exposure ----------------------------------------------------------------------------

SetExposure computeSetExposure(const p::Protocol& protocol, bool preview) {
  std::vector<p::StimulusSpec> specs = p::expand(protocol);
  APPARATUS_CHECK(!specs.empty());
  const p::ToneMapSpec& tone = specs.front().stimulus.tonemap;
  if (tone.exposureMode == p::ExposureMode::Fixed)
    return {tone.exposure,
            fmt::format("fixed by the protocol ({})", formatParameter(tone.exposure))};
  for (const auto& s : specs)
    if (s.stimulus.tonemap.exposureMode != tone.exposureMode ||
        s.stimulus.tonemap.percentile != tone.percentile ||
        s.stimulus.tonemap.percentileTo != tone.percentileTo)
      throw core::Error("generate.tonemap",
                        "a set-percentile exposure needs the same tone mapping for every stimulus",
                        protocol.stimuli.loc, "make tonemap constant over the stimulus space");

  // A quick look at frame 0 of every distinct render (64 x 64, 16 samples, no noise target):
  // enough pixels for a stable percentile, cheap next to the real renders.
  constexpr int kSize = 64, kSpp = 16;
  std::map<std::string, std::size_t> distinct;
  SynthesisSettings probe;
  probe.protocolSeed = protocol.seed;
  probe.preview = false;
  std::vector<core::Image> frames;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const p::StimulusParams& params = specs[i].stimulus;
    if (params.source) {
      frames.push_back(loadSource(*params.source).frame(0));
      continue;
    }
    p::StimulusParams small = params;
    small.render.width = kSize;
    small.render.height =
        kSize * std::max(1, params.render.height) / std::max(1, params.render.width);
    small.render.height = std::max(8, small.render.height);
    small.render.minSpp = kSpp;
    small.render.maxSpp = kSpp;
    small.render.noise = 64;
    small.animation.kind = p::AnimationKind::None;
    std::string key = renderKey(small, probe);
    if (!distinct.emplace(key, i).second) continue;
    renderer::Scene scene = makeScene(small);
    renderer::RenderSettings rs =
        makeRenderSettings(small.render, makeDisplayTransform(small.tonemap, 1.0),
                           core::deriveSeed(protocol.seed, "exposure/" + key), false);
    rs.noiseTarget = 0;
    rs.outputs = {false, false, false, false};
    frames.push_back(renderer::render(scene, rs).toImage());
  }
  std::vector<const core::Image*> pointers;
  for (const auto& f : frames) pointers.push_back(&f);
  renderer::DisplayTransform t = makeDisplayTransform(tone, 1.0);
  double exposure = exposureFromPercentile(pointers, tone.percentile, tone.percentileTo, t.tone);
  (void)preview;
  return {exposure,
          fmt::format("object luminance percentile {} mapped to {} over {} renders "
                      "({}x{} px, {} spp, frame 0)",
                      formatParameter(tone.percentile), formatParameter(tone.percentileTo),
                      frames.size(), kSize, kSize, kSpp)};
}

json generationSettings(const p::Protocol& protocol, const GenerateOptions& options,
                        const SetExposure& exposure) {
  json axes = json::array();
  for (const auto& v : protocol.stimuli.space.variables)
    if (!v.isText) axes.push_back(v.name);
  return {{"preview", options.preview},
          {"exposure", p::normaliseNumber(exposure.exposure)},
          {"exposure_source", exposure.how},
          {"software", std::string(core::versionNumber())},
          {"axes", axes},
          {"title", protocol.title.empty() ? protocol.name : protocol.title}};
}

// ---- writing one stimulus ------------------------------------------------------------------

static ManifestFile fileEntry(const fs::path& dir, const std::string& relative,
                              const std::string& role, int frame) {
  fs::path path = dir / relative;
  ManifestFile f;
  f.path = relative;
  f.role = role;
  f.frame = frame;
  f.sha256 = core::sha256FileHex(path);
  f.bytes = fs::file_size(path);
  return f;
}

// The stimulus's canonical parameters, plus the physical correlates of the material it shows.
static json manifestParams(const p::StimulusSpec& spec) {
  json params = spec.params;
  if (json correlates = correlatesJson(spec.stimulus); !correlates.is_null())
    params["correlates"] = correlates;
  return params;
}

// EXR metadata that identifies the stimulus; render statistics are kept as the film gives them.
static void tagImage(core::Image& image, const p::StimulusSpec& spec, int frame) {
  image.attributes()["apparatus.stimulus_id"] = spec.id;
  image.attributes()["apparatus.protocol"] = spec.protocolName;
  image.attributes()["apparatus.protocol_hash"] = spec.protocolHash;
  image.attributes()["apparatus.frame"] = std::to_string(frame);
  image.attributes()["apparatus.params"] = spec.params.dump();
}

// The frames are written in parallel, on `threads` threads (their files are independent; the
// manifest lists them in frame order whichever finishes first): encoding a frame's EXR and PNGs
// and hashing them costs about a seventh of its render's time, which one core alone added to
// the set's wall time while the other idled.
static ManifestStimulus writeStimulus(const fs::path& dir, const p::StimulusSpec& spec,
                                      const BaseFrames& base, double exposure,
                                      std::uint64_t protocolSeed, int threads) {
  const fs::path stimulusDir = dir / spec.id;
  core::createDirectories(stimulusDir);
  ManifestStimulus entry;
  entry.id = spec.id;
  entry.index = spec.index;
  entry.seed = spec.seed;
  entry.space = spec.space;
  entry.params = manifestParams(spec);
  entry.frames = int(base.frameCount());
  entry.fps = base.fps;
  entry.stats = base.stats;
  const renderer::DisplayTransform display = makeDisplayTransform(spec.stimulus.tonemap, exposure);
  core::PngWriteOptions png;
  png.bitDepth = spec.stimulus.tonemap.pngBits;
  png.encodeSrgb = false;  // toneMap() has encoded them
  png.tagSrgb = true;
  core::PngWriteOptions mask;
  mask.bitDepth = spec.stimulus.tonemap.pngBits;
  mask.encodeSrgb = false;
  std::vector<std::array<ManifestFile, 3>> files(base.frameCount());
  // A rock shows most poses at two frames, from one image: it is manipulated, tone-mapped and
  // encoded once; the second frame's EXR copies the first's compressed pixels under its own
  // header (the same bytes an encoding would give).
  std::vector<std::vector<std::size_t>> framesOf(base.images.size());
  for (std::size_t i = 0; i < base.frameCount(); ++i) framesOf[base.imageOf[i]].push_back(i);
  auto writeImage = [&](std::size_t image) {
    if (framesOf[image].empty()) return;
    core::Image linear =
        applyManipulations(base.images[image], spec.stimulus.manipulations, protocolSeed);
    core::Image shown;
    fs::path firstExr;
    for (std::size_t i : framesOf[image]) {
      const int frame = base.frameIndices[i];
      tagImage(linear, spec, frame);
      const std::string stem = fmt::format("{}/frame-{:03}", spec.id, frame);
      if (firstExr.empty()) {
        core::ExrWriteOptions exr;
        exr.pixelType = core::ExrPixelType::Half;
        core::writeExr(dir / (stem + ".exr"), linear, exr);
        firstExr = dir / (stem + ".exr");
        shown = toneMap(linear, display);
      } else {
        core::copyExrWithAttributes(firstExr, dir / (stem + ".exr"), linear.attributes());
        shown.attributes() = linear.attributes();  // as toneMap() gives them
      }
      core::writePng(dir / (stem + ".png"), shown, png);
      core::Image maskImage(shown.width(), shown.height(), {"Y"});
      const auto alpha = shown.channel("A");
      std::copy(alpha.begin(), alpha.end(), maskImage.channel("Y").begin());
      std::string alphaName = fmt::format("{}/mask-{:03}.png", spec.id, frame);
      core::writePng(dir / alphaName, maskImage, mask);
      files[i] = {fileEntry(dir, stem + ".exr", "exr", frame),
                  fileEntry(dir, stem + ".png", "png", frame),
                  fileEntry(dir, alphaName, "mask", frame)};
    }
  };
  tbb::task_arena arena(std::max(1, threads));
  arena.execute([&] {
    tbb::parallel_for(std::size_t(0), framesOf.size(),
                      [&](std::size_t image) { writeImage(image); });
  });
  for (const auto& frameFiles : files)
    entry.files.insert(entry.files.end(), frameFiles.begin(), frameFiles.end());
  return entry;
}

// ---- the set -------------------------------------------------------------------------------

// Temporary files a killed run left behind (core::AtomicFile names them ".NAME.tmp-PID-N"). One
// whose writer is still running (another generate in this folder) is left to it.
static void removeTemporaries(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  std::vector<fs::path> doomed;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const auto at = name.rfind(".tmp-");
    if (name.size() < 2 || name[0] != '.' || at == std::string::npos) continue;
    const long pid = std::strtol(name.c_str() + at + 5, nullptr, 10);
    if (pid > 0 && pid != long(::getpid()) && (::kill(pid_t(pid), 0) == 0 || errno == EPERM))
      continue;
    doomed.push_back(entry.path());
  }
  for (const auto& path : doomed) fs::remove(path, ec);
}

fs::path writeContactSheet(const fs::path& dir, const Manifest& manifest) {
  std::vector<ContactSheetItem> items;
  for (const auto& s : manifest.stimuli) {
    auto pngs = s.filesWithRole("png");
    if (pngs.empty()) continue;
    core::Image frame = core::readPng(dir / pngs.front()->path);
    // Composite over the sheet's gray in display space.
    const float background = 0.18f;
    core::Image rgb(frame.width(), frame.height(), {"R", "G", "B"});
    auto a = frame.channel("A");
    for (const char* c : {"R", "G", "B"}) {
      auto src = frame.channel(c);
      auto dst = rgb.channel(c);
      for (std::size_t i = 0; i < src.size(); ++i) dst[i] = src[i] * a[i] + background * (1 - a[i]);
    }
    items.push_back({s.id, s.space, std::move(rgb)});
  }
  if (items.empty()) return {};
  ContactSheetOptions options;
  for (const auto& axis : manifest.settings.value("axes", json::array()))
    options.axes.push_back(axis.get<std::string>());
  // A grid needs every stimulus to have every axis (cleared after the loops: clearing the
  // vector the inner loop walks would leave it reading destroyed strings).
  const bool everyAxis = std::all_of(items.begin(), items.end(), [&](const auto& it) {
    return std::all_of(options.axes.begin(), options.axes.end(),
                       [&](const std::string& axis) { return it.coordinates.count(axis) > 0; });
  });
  if (!everyAxis) options.axes.clear();
  options.title = manifest.settings.value("title", manifest.protocolName);
  if (manifest.settings.value("preview", false)) options.title += "  (preview)";
  core::Image sheet = makeContactSheet(items, options);
  fs::path out = dir / "contact-sheet.png";
  core::PngWriteOptions png;
  png.encodeSrgb = false;
  png.tagSrgb = true;
  core::writePng(out, sheet, png);
  return out;
}

GenerateReport generateSet(const p::Protocol& protocol, const GenerateOptions& options) {
  auto start = std::chrono::steady_clock::now();
  if (options.shard.count < 1 || options.shard.index < 1 ||
      options.shard.index > options.shard.count)
    throw core::Error(
        "generate.shard",
        fmt::format("shard {}/{} does not exist", options.shard.index, options.shard.count), {},
        "use --shard I/N with 1 <= I <= N");
  core::createDirectories(options.outDir);
  const fs::path manifestPath = options.outDir / "manifest.json";
  // A run killed while it wrote the manifest or the contact sheet left a temporary here.
  removeTemporaries(options.outDir);

  std::vector<p::StimulusSpec> all = p::expand(protocol);
  const std::vector<int> shardOf = assignShards(all, options.shard.count, options.preview);
  std::vector<const p::StimulusSpec*> specs;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (shardOf[i] == options.shard.index) specs.push_back(&all[i]);

  // What is already on disk.
  Manifest old;
  bool haveOld = false;
  if (fs::exists(manifestPath)) {
    old = readManifest(manifestPath);
    haveOld = true;
    if (old.protocolName != protocol.name)
      throw core::Error("generate.other-protocol",
                        fmt::format("{} holds the stimulus set of protocol '{}', not '{}'",
                                    options.outDir.string(), old.protocolName, protocol.name),
                        core::FileLoc{manifestPath.string()}, "choose another --out folder");
  }

  // The set's exposure depends on every stimulus of the protocol; an unchanged protocol made by
  // the same software has the exposure its manifest records, with no need to look again.
  SetExposure exposure;
  if (haveOld && old.protocolHash == protocol.hash &&
      old.settings.value("preview", !options.preview) == options.preview &&
      old.settings.value("software", "") == core::versionNumber() &&
      old.settings.contains("exposure")) {
    exposure = {old.settings["exposure"].get<double>(), old.settings.value("exposure_source", "")};
  } else {
    exposure = computeSetExposure(protocol, options.preview);
  }
  json settings = generationSettings(protocol, options, exposure);
  const bool settingsMatch = haveOld && old.settings == settings;

  Manifest manifest;
  manifest.protocolName = protocol.name;
  manifest.protocolHash = protocol.hash;
  manifest.softwareVersion = std::string(core::softwareVersion());
  manifest.createdUtc = utcNow();
  manifest.settings = settings;

  GenerateReport report;
  report.stimuli = int(specs.size());
  report.exposure = exposure.exposure;
  std::set<std::string> wanted;
  for (const auto* s : specs) wanted.insert(s->id);
  if (haveOld)
    for (const auto& s : old.stimuli)
      if (!wanted.count(s.id) && !(options.shard.count > 1)) report.stale.push_back(s.id);

  std::vector<const p::StimulusSpec*> todo;
  for (const auto* s : specs) {
    const ManifestStimulus* previous = settingsMatch ? old.find(s->id) : nullptr;
    if (previous && verifyStimulus(options.outDir, *previous).empty()) {
      manifest.stimuli.push_back(*previous);
      manifest.stimuli.back().index = s->index;
      manifest.stimuli.back().params = manifestParams(*s);
      ++report.kept;
    } else {
      todo.push_back(s);
      removeTemporaries(options.outDir / s->id);
    }
  }
  auto byIndex = [](const ManifestStimulus& a, const ManifestStimulus& b) {
    return a.index < b.index;
  };
  writeManifest(manifestPath, manifest);

  // Stimuli sharing a base render are made together, from one render.
  SynthesisSettings synthesis;
  synthesis.preview = options.preview;
  synthesis.exposure = exposure.exposure;
  synthesis.protocolSeed = protocol.seed;
  std::map<std::string, std::vector<const p::StimulusSpec*>> groups;
  std::vector<std::string> groupOrder;
  int totalFrames = 0;
  for (const auto* s : todo) {
    std::string key = s->stimulus.source ? "source/" + s->id : renderKey(s->stimulus, synthesis);
    if (!groups.count(key)) groupOrder.push_back(key);
    groups[key].push_back(s);
    totalFrames += int(framesToRender(s->stimulus.animation, options.preview).size());
  }

  const int jobs = std::max(1, std::min<int>(options.jobs, int(groupOrder.size())));
  const int cores = options.threads > 0 ? options.threads
                                        : int(std::max(1u, std::thread::hardware_concurrency()));
  synthesis.threads = std::max(1, cores / jobs);

  core::Progress progress(fmt::format("generate {}", protocol.name), std::int64_t(todo.size()),
                          "stimuli");
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  auto worker = [&] {
    for (;;) {
      {
        std::lock_guard lock(mutex);
        if (failure) return;
      }
      std::size_t g = next.fetch_add(1);
      if (g >= groupOrder.size()) return;
      const auto& members = groups[groupOrder[g]];
      try {
        progress.setNote(members.front()->id);
        BaseFrames base = makeBase(members.front()->stimulus, synthesis);
        for (const auto* spec : members) {
          auto t0 = std::chrono::steady_clock::now();
          ManifestStimulus entry = writeStimulus(options.outDir, *spec, base, exposure.exposure,
                                                 protocol.seed, synthesis.threads);
          // The render's time is counted once, by the first stimulus made from it.
          if (spec != members.front()) entry.stats.seconds = 0;
          entry.stats.seconds +=
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          std::lock_guard lock(mutex);
          manifest.stimuli.push_back(std::move(entry));
          std::stable_sort(manifest.stimuli.begin(), manifest.stimuli.end(), byIndex);
          writeManifest(manifestPath, manifest);
          report.made++;
          report.frames += int(base.frameCount());
          progress.advance();
        }
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!failure) failure = std::current_exception();
        return;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  progress.finish();
  (void)totalFrames;
  if (failure) std::rethrow_exception(failure);

  std::stable_sort(manifest.stimuli.begin(), manifest.stimuli.end(), byIndex);
  writeManifest(manifestPath, manifest);
  report.manifest = manifestPath;
  if (options.contactSheet) report.contactSheet = writeContactSheet(options.outDir, manifest);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

// ---- merging shards ------------------------------------------------------------------------

MergeReport mergeSets(const fs::path& outDir, const std::vector<fs::path>& shardDirs) {
  auto start = std::chrono::steady_clock::now();
  if (shardDirs.empty()) throw core::Error("merge.no-input", "no shard folders given");
  Manifest merged;
  bool first = true;
  std::map<std::string, fs::path> from;
  std::vector<std::pair<ManifestStimulus, fs::path>> entries;
  for (const auto& dir : shardDirs) {
    const fs::path path = dir / "manifest.json";
    Manifest m = readManifest(path);
    if (first) {
      merged.protocolName = m.protocolName;
      merged.protocolHash = m.protocolHash;
      merged.softwareVersion = m.softwareVersion;
      merged.settings = m.settings;
      first = false;
    } else if (m.protocolHash != merged.protocolHash) {
      throw core::Error(
          "merge.mismatch",
          fmt::format("shard is from another protocol (hash {}, the first shard's is {})",
                      m.protocolHash.substr(0, 12), merged.protocolHash.substr(0, 12)),
          core::FileLoc{path.string()}, "merge only shards of one protocol");
    } else if (m.settings != merged.settings) {
      throw core::Error("merge.mismatch",
                        "shard was generated with other settings (preview, exposure "
                        "or software version differ)",
                        core::FileLoc{path.string()},
                        "regenerate the shards with the same options");
    }
    auto problems = verifyFiles(dir, m);
    if (!problems.empty())
      throw core::Error("merge.corrupt",
                        fmt::format("{}: {} ({} problems in this shard)", problems[0].path,
                                    problems[0].problem, problems.size()),
                        core::FileLoc{path.string()},
                        "regenerate the shard, or check it with apparatus verify");
    for (auto& s : m.stimuli) {
      if (auto it = from.find(s.id); it != from.end()) {
        const ManifestStimulus* other = nullptr;
        for (const auto& [e, d] : entries)
          if (e.id == s.id) other = &e;
        bool same = other && other->files.size() == s.files.size();
        for (std::size_t i = 0; same && i < s.files.size(); ++i)
          same = other->files[i].sha256 == s.files[i].sha256;
        if (!same)
          throw core::Error("merge.conflict",
                            fmt::format("stimulus {} is in {} and {} with different files", s.id,
                                        it->second.string(), dir.string()),
                            core::FileLoc{path.string()});
        continue;
      }
      from[s.id] = dir;
      entries.emplace_back(s, dir);
    }
  }
  core::createDirectories(outDir);
  MergeReport report;
  for (const auto& [s, dir] : entries) {
    if (fs::weakly_canonical(dir) != fs::weakly_canonical(outDir)) {
      core::createDirectories(outDir / s.id);
      for (const auto& f : s.files) {
        core::writeFileAtomic(outDir / f.path, core::readFile(dir / f.path, std::size_t(1) << 32));
        if (core::sha256FileHex(outDir / f.path) != f.sha256)
          throw core::Error("merge.copy", "copied file does not match its hash",
                            core::FileLoc{(outDir / f.path).string()});
        ++report.files;
      }
    }
    merged.stimuli.push_back(s);
  }
  std::stable_sort(
      merged.stimuli.begin(), merged.stimuli.end(),
      [](const ManifestStimulus& a, const ManifestStimulus& b) { return a.index < b.index; });
  merged.createdUtc = utcNow();
  writeManifest(outDir / "manifest.json", merged);
  writeContactSheet(outDir, merged);
  report.stimuli = int(merged.stimuli.size());
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace apparatus::stimuli
