// Stimulus-set generation: determinism, resume, integrity, sharding, interruption.
#include "core/error.hpp"
#include "core/file_io.hpp"
#include "core/image_io.hpp"
#include "protocols/protocol.hpp"
#include "stimuli/generate.hpp"
#include "stimuli/scene_mapping.hpp"
#include "support/run_command.hpp"
#include "support/test_protocols.hpp"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>
#include <map>
#include <set>
#include <thread>
#include <unistd.h>

using namespace apparatus;
namespace fs = std::filesystem;

namespace {

protocols::Protocol tinyProtocol(const test::TempDir& dir) {
  core::writeFileAtomic(dir / "tiny.yaml", test::kTinySetProtocol);
  return protocols::load(dir / "tiny.yaml");
}

std::map<std::string, std::string> folderBytes(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "manifest.json")
      out[fs::relative(e.path(), dir).string()] = core::readFile(e.path());
  return out;
}

nlohmann::json manifestWithoutTiming(const fs::path& dir) {
  return stimuli::toJson(stimuli::readManifest(dir / "manifest.json"), false);
}

}  // namespace

TEST_CASE("generating twice gives identical bytes and the second run makes nothing",
          "[stimuli][generate]") {
  test::TempDir dir;
  auto protocol = tinyProtocol(dir);
  stimuli::GenerateOptions options;
  options.outDir = dir / "set";
  auto first = stimuli::generateSet(protocol, options);
  CHECK(first.stimuli == 4);
  CHECK(first.made == 4);
  CHECK(first.frames == 8);
  auto bytes = folderBytes(options.outDir);
  CHECK(bytes.size() == 4 * 2 * 3 + 1);  // exr, png, mask per frame + contact sheet
  // A rock of two frames turns by sin(0) and sin(pi): one pose, rendered once, so both frames
  // hold the same pixels in every channel (only the frame number in the header differs).
  int pairs = 0;
  for (const auto& e : fs::directory_iterator(options.outDir))
    if (e.is_directory()) {
      const core::Image f0 = core::readImage(e.path() / "frame-000.exr");
      const core::Image f1 = core::readImage(e.path() / "frame-001.exr");
      REQUIRE(f0.channelNames() == f1.channelNames());
      for (const auto& name : f0.channelNames()) {
        INFO(e.path().filename().string() << " channel " << name);
        const auto a = f0.channel(name), b = f1.channel(name);
        CHECK(std::equal(a.begin(), a.end(), b.begin(), b.end()));
      }
      ++pairs;
    }
  CHECK(pairs == 4);

  auto t0 = std::chrono::steady_clock::now();
  auto second = stimuli::generateSet(protocol, options);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(second.made == 0);
  CHECK(second.kept == 4);
  INFO("second run took " << seconds << " s");
  CHECK(seconds < 5);  // no rendering at all; generous for a loaded CI machine
  CHECK(folderBytes(options.outDir) == bytes);

  // A fresh folder, one render thread: the same bytes again.
  stimuli::GenerateOptions single = options;
  single.outDir = dir / "set-1-thread";
  single.threads = 1;
  stimuli::generateSet(protocol, single);
  CHECK(folderBytes(single.outDir) == bytes);
  CHECK(manifestWithoutTiming(single.outDir) == manifestWithoutTiming(options.outDir));
}

TEST_CASE("a missing or altered file re-makes only its stimulus; verify reports it",
          "[stimuli][generate]") {
  test::TempDir dir;
  auto protocol = tinyProtocol(dir);
  stimuli::GenerateOptions options;
  options.outDir = dir / "set";
  stimuli::generateSet(protocol, options);
  auto bytes = folderBytes(options.outDir);
  auto manifest = stimuli::readManifest(options.outDir / "manifest.json");
  const auto& victim = manifest.stimuli[1];

  // Flip one byte: verify names the file.
  fs::path altered = options.outDir / victim.files[0].path;
  std::string content = core::readFile(altered);
  content[content.size() / 2] ^= 0x01;
  core::writeFileAtomic(altered, content);
  auto problems = stimuli::verifyFiles(options.outDir, manifest);
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].path == victim.files[0].path);
  CHECK(problems[0].problem == "hash differs");
  auto cli = test::runApparatus({"verify", options.outDir.string()});
  CHECK(cli.exitCode == 1);
  CHECK_THAT(cli.err, Catch::Contains(victim.files[0].path));

  auto again = stimuli::generateSet(protocol, options);
  CHECK(again.made == 1);
  CHECK(again.kept == 3);
  CHECK(folderBytes(options.outDir) == bytes);

  fs::remove(options.outDir / manifest.stimuli[2].files[3].path);
  auto third = stimuli::generateSet(protocol, options);
  CHECK(third.made == 1);
  CHECK(folderBytes(options.outDir) == bytes);
  CHECK(test::runApparatus({"verify", options.outDir.string()}).exitCode == 0);
}

TEST_CASE("sharded generation merged equals the unsharded set", "[stimuli][generate][shard]") {
  test::TempDir dir;
  auto protocol = tinyProtocol(dir);
  stimuli::GenerateOptions whole;
  whole.outDir = dir / "whole";
  stimuli::generateSet(protocol, whole);

  std::vector<fs::path> shards;
  int total = 0;
  for (int i = 1; i <= 3; ++i) {
    stimuli::GenerateOptions part;
    part.outDir = dir / ("shard-" + std::to_string(i));
    part.shard = {i, 3};
    total += stimuli::generateSet(protocol, part).stimuli;
    shards.push_back(part.outDir);
  }
  CHECK(total == 4);
  auto merged = stimuli::mergeSets(dir / "merged", shards);
  CHECK(merged.stimuli == 4);
  CHECK(folderBytes(dir / "merged") == folderBytes(whole.outDir));
  CHECK(manifestWithoutTiming(dir / "merged") == manifestWithoutTiming(whole.outDir));

  // A shard from another protocol is refused.
  test::TempDir other;
  std::string text = test::kTinySetProtocol;
  text.replace(text.find("seed: 3"), 7, "seed: 4");
  core::writeFileAtomic(other / "tiny.yaml", text);
  stimuli::GenerateOptions foreign;
  foreign.outDir = other / "set";
  foreign.shard = {1, 3};
  stimuli::generateSet(protocols::load(other / "tiny.yaml"), foreign);
  CHECK_THROWS_AS(stimuli::mergeSets(dir / "merged2", {shards[0], foreign.outDir}), core::Error);
}

TEST_CASE("a killed generation leaves a manifest of complete stimuli only",
          "[stimuli][generate][kill]") {
  test::TempDir dir;
  core::writeFileAtomic(dir / "tiny.yaml", test::kTinySetProtocol);
  const std::string out = dir / "set";
  int killedEarly = 0;
  for (int attempt = 0; attempt < 6; ++attempt) {
    pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      int devnull = ::open("/dev/null", O_WRONLY);
      ::dup2(devnull, 1);
      ::dup2(devnull, 2);
      ::execl(APPARATUS_BINARY, APPARATUS_BINARY, "generate", (dir / "tiny.yaml").c_str(), "--out",
              out.c_str(), "--threads", "1", (char*)nullptr);
      _exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(150 + 170 * attempt));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    killedEarly += WIFSIGNALED(status);
    if (fs::exists(fs::path(out) / "manifest.json")) {
      auto manifest = stimuli::readManifest(fs::path(out) / "manifest.json");
      CHECK(stimuli::verifyFiles(out, manifest).empty());
    }
  }
  INFO("runs killed before they finished: " << killedEarly);
  auto finish = test::runApparatus({"generate", dir / "tiny.yaml", "--out", out});
  REQUIRE(finish.exitCode == 0);
  auto manifest = stimuli::readManifest(fs::path(out) / "manifest.json");
  CHECK(manifest.stimuli.size() == 4);
  CHECK(stimuli::verifyFiles(out, manifest).empty());
  // No temporary files remain in the stimulus folders.
  for (const auto& e : fs::recursive_directory_iterator(out))
    CHECK(e.path().filename().string().find(".tmp-") == std::string::npos);
}

TEST_CASE(
    "a run removes the temporaries a killed run left beside the manifest, not a live writer's",
    "[stimuli][generate][kill]") {
  // What the kill test above meets only when a kill lands while the manifest or the contact
  // sheet is being written.
  test::TempDir dir;
  auto protocol = tinyProtocol(dir);
  stimuli::GenerateOptions options;
  options.outDir = dir / "set";
  stimuli::generateSet(protocol, options);
  // A process that has ended, and one that runs for certain (init).
  const pid_t gone = ::fork();
  REQUIRE(gone >= 0);
  if (gone == 0) _exit(0);
  ::waitpid(gone, nullptr, 0);
  const fs::path manifestTemp = options.outDir / fmt::format(".manifest.json.tmp-{}-0", gone);
  const fs::path sheetTemp = options.outDir / fmt::format(".contact-sheet.png.tmp-{}-7", gone);
  const fs::path liveTemp = options.outDir / ".manifest.json.tmp-1-0";
  for (const auto& path : {manifestTemp, sheetTemp, liveTemp}) core::writeFileAtomic(path, "half");
  const auto again = stimuli::generateSet(protocol, options);
  CHECK(again.made == 0);
  CHECK_FALSE(fs::exists(manifestTemp));
  CHECK_FALSE(fs::exists(sheetTemp));
  CHECK(fs::exists(liveTemp));
}

TEST_CASE("an output folder that cannot be created is a clear error", "[stimuli][generate]") {
  test::TempDir dir;
  auto protocol = tinyProtocol(dir);
  core::writeFileAtomic(dir / "a-file", "x");
  stimuli::GenerateOptions options;
  options.outDir = fs::path(dir / "a-file") / "set";
  try {
    stimuli::generateSet(protocol, options);
    FAIL("expected an error");
  } catch (const core::Error& e) {
    CHECK(e.code() == "file.write");
    CHECK_THAT(e.format(), Catch::Contains("a-file/set"));
  }
}

TEST_CASE("shards are balanced and keep the stimuli of one render together",
          "[stimuli][generate][shard]") {
  // 25 materials, each its own render: 25 shards get one each, 4 shards six or seven.
  const auto hazy = protocols::expand(
      protocols::load(fs::path(APPARATUS_SOURCE_DIR) / "protocols/hazy-gloss-rating.yaml"));
  REQUIRE(hazy.size() == 25);
  for (int n : {25, 4}) {
    std::map<int, int> count;
    for (int s : stimuli::assignShards(hazy, n, false)) count[s]++;
    INFO(n << " shards");
    REQUIRE(int(count.size()) == n);
    for (const auto& [shard, c] : count) CHECK((c == 25 / n || c == 25 / n + 1));
  }
  // 4 objects x 13 warps share 4 renders: 4 shards make one object each.
  const auto warp = protocols::expand(
      protocols::load(fs::path(APPARATUS_SOURCE_DIR) / "protocols/warp-sharpness-2afc.yaml"));
  REQUIRE(warp.size() == 52);
  const std::vector<int> shardOf = stimuli::assignShards(warp, 4, false);
  std::map<double, std::set<int>> shardsOfObject;
  std::map<int, int> count;
  for (std::size_t i = 0; i < warp.size(); ++i) {
    shardsOfObject[warp[i].space.at("object")].insert(shardOf[i]);
    count[shardOf[i]]++;
  }
  for (const auto& [object, shards] : shardsOfObject) CHECK(shards.size() == 1);
  CHECK(count.size() == 4);
  for (const auto& [shard, c] : count) CHECK(c == 13);
  // The same protocol always gives the same partition.
  CHECK(stimuli::assignShards(warp, 4, false) == shardOf);
  CHECK(stimuli::assignShards(warp, 1, false) == std::vector<int>(52, 1));
}

TEST_CASE("render.probe_table reaches the renderer's settings", "[stimuli][render]") {
  protocols::RenderSpec spec;
  const renderer::DisplayTransform display;
  CHECK(stimuli::makeRenderSettings(spec, display, 1, false).probeTable ==
        renderer::ProbeTable::Auto);
  spec.probeTable = protocols::ProbeTableUse::On;
  CHECK(stimuli::makeRenderSettings(spec, display, 1, false).probeTable ==
        renderer::ProbeTable::On);
  spec.probeTable = protocols::ProbeTableUse::Off;
  CHECK(stimuli::makeRenderSettings(spec, display, 1, false).probeTable ==
        renderer::ProbeTable::Off);
  CHECK(stimuli::makeRenderSettings(spec, display, 1, true).probeTable ==
        renderer::ProbeTable::Off);
}

TEST_CASE("the display's background reaches the renderer as what noise is measured over",
          "[stimuli][render]") {
  protocols::RenderSpec spec;
  const renderer::DisplayTransform display;
  CHECK(stimuli::makeRenderSettings(spec, display, 1, false).shownOver == 0.5);
  spec.shownOver = 0.2;
  CHECK(stimuli::makeRenderSettings(spec, display, 1, false).shownOver == 0.2);
  CHECK(stimuli::makeRenderSettings(spec, display, 1, true).shownOver == 0.2);
}

TEST_CASE("a contact sheet of stimuli that lack an axis is drawn without the grid",
          "[stimuli][generate]") {
  // A manifest whose stimuli do not all have every axis (edited, or merged from sets of other
  // spaces) gets a sheet without the grid, which needs every coordinate. The axes are renamed
  // to names too long for a string's inline buffer, so that reading one after it was destroyed
  // (as the check once did, clearing the axes while it walked them) is a use after free that
  // the AddressSanitizer build reports.
  test::TempDir dir;
  auto protocol = tinyProtocol(dir);
  stimuli::GenerateOptions options;
  options.outDir = dir / "set";
  options.contactSheet = false;
  stimuli::generateSet(protocol, options);
  stimuli::Manifest manifest = stimuli::readManifest(options.outDir / "manifest.json");
  REQUIRE(manifest.stimuli.size() == 4);
  const std::string first = "the wide lobe's roughness, alpha_w";
  const std::string second = "the narrow lobe's share of the reflectance";
  manifest.settings["axes"] = {first, second};
  for (auto& s : manifest.stimuli) {
    s.space[first] = s.space.at("alpha_w");
    s.space[second] = s.space.at("ratio_n");
  }
  const core::Image grid = core::readImage(stimuli::writeContactSheet(options.outDir, manifest));
  REQUIRE(manifest.stimuli[1].space.erase(first) == 1);
  const core::Image plain = core::readImage(stimuli::writeContactSheet(options.outDir, manifest));
  // Without the grid there are no axis labels: the sheet is smaller.
  CHECK(plain.width() * plain.height() < grid.width() * grid.height());
}
