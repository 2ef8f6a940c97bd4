// Generating the stimulus set of a protocol on disk: every stimulus's frames (linear EXR with
// AOVs, display-referred PNG, alpha mask), manifest.json and contact-sheet.png.
//
// Layout of a set folder DIR:
//   DIR/manifest.json                      the manifest (stimuli/manifest.hpp)
//   DIR/contact-sheet.png                  frame 0 of every stimulus over the stimulus space
//   DIR/<stimulus id>/frame-NNN.exr        linear radiance + AOVs + layers (NNN: animation frame)
//   DIR/<stimulus id>/frame-NNN.png        tone mapped, sRGB, straight alpha
//   DIR/<stimulus id>/mask-NNN.png         the alpha mask, linear gray
//
// Resume and integrity: a stimulus is skipped when the manifest lists it with the same
// generation settings and every file still has its recorded size and SHA-256; otherwise it is
// made again. Files are written under temporary names and renamed; the manifest is rewritten
// (atomically) after each finished stimulus, so after a crash or a kill it lists only complete
// stimuli. A full disk or an unwritable folder stops with an Error naming the file, leaving
// the manifest as it was after the last complete stimulus.
//
// Sharding: `shard` {index i in 1..n, count n} makes only the stimuli assignShards() gives to
// shard i: a deterministic partition of the protocol's stimuli that keeps the stimuli sharing a
// base render together and balances the shards' render cost. Exposure is computed over the
// whole set in every shard, so shards agree; `mergeSets` joins shard folders into one set.
#pragma once

#include "protocols/protocol.hpp"
#include "protocols/stimulus_spec.hpp"
#include "stimuli/manifest.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace apparatus::stimuli {

struct Shard {
  int index = 1;  // 1-based
  int count = 1;
};

// The shard (1..count) of each stimulus of `specs`, the protocol's whole expansion, in order.
// Stimuli that share a base render (renderKey; e.g. the warped versions of one object) form one
// group, made by one shard so the render is made once. Groups are taken by decreasing cost
// (frames x pixels of the render; ties broken by a hash of the group's key, then the key) and
// each goes to the shard with the least cost so far (the lowest index among equals). The result
// depends only on the protocol and `preview`, so every shard of a job array computes the same
// partition; with at least as many groups as shards, no shard is empty.
std::vector<int> assignShards(const std::vector<protocols::StimulusSpec>& specs, int count,
                              bool preview);

struct GenerateOptions {
  std::filesystem::path outDir;
  bool preview = false;
  int jobs = 1;        // stimuli made at the same time
  int threads = 0;     // renderer threads in all; 0 = all cores
  Shard shard;
  bool contactSheet = true;
};

struct GenerateReport {
  int stimuli = 0;     // in this shard
  int made = 0;
  int kept = 0;        // already complete on disk
  int frames = 0;      // frames made
  double exposure = 1;
  double seconds = 0;
  std::filesystem::path manifest;
  std::filesystem::path contactSheet;
  std::vector<std::string> stale;  // ids in the old manifest that the protocol no longer has
};

GenerateReport generateSet(const protocols::Protocol& protocol, const GenerateOptions& options);

// The exposure of a set, with a sentence saying how it was obtained (for the manifest).
struct SetExposure {
  double exposure = 1;
  std::string how;
};
SetExposure computeSetExposure(const protocols::Protocol& protocol, bool preview);

// The generation settings recorded in a manifest; a stimulus is reused only when they match.
nlohmann::json generationSettings(const protocols::Protocol& protocol,
                                  const GenerateOptions& options, const SetExposure& exposure);

// Writes DIR/contact-sheet.png from the manifest's frame-0 PNGs.
// The axes are the manifest's settings["axes"] (the protocol's numeric space variables).
std::filesystem::path writeContactSheet(const std::filesystem::path& dir, const Manifest& manifest);

// Joins shard folders into `outDir` (copying files, verifying every hash): one manifest in
// expansion order and one contact sheet. Refuses shards of different protocols or settings,
// and a stimulus listed twice with different files.
struct MergeReport {
  int stimuli = 0;
  int files = 0;
  double seconds = 0;
};
MergeReport mergeSets(const std::filesystem::path& outDir,
                      const std::vector<std::filesystem::path>& shardDirs);

}  // namespace apparatus::stimuli
