// The manifest of a stimulus set: manifest.json beside the frames.
//
// It lists every complete stimulus with its resolved parameters, seed, files and their SHA-256,
// and render statistics. Generation rewrites it (atomically) after each finished stimulus, so
// after a crash it lists exactly the stimuli whose files are complete. The experiment runner
// reads it to find frames and to check, before the first trial, that no file was altered.
//
// Reproducibility: everything except the timing fields (`seconds`, `created_utc`) is a pure
// function of the protocol and the software version; `contentHash()` covers exactly that part.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace apparatus::stimuli {

struct ManifestFile {
  std::string path;    // relative to the set folder, '/'-separated
  std::string role;    // "exr" (linear, all channels), "png" (display-referred), "mask"
  int frame = 0;       // animation frame index
  std::string sha256;  // lowercase hex
  std::uint64_t bytes = 0;
};

struct RenderStats {
  double meanSpp = 0;       // samples per pixel, averaged over pixels and frames
  double maxSpp = 0;
  double noise = 0;         // largest per-frame noise reached, in 8-bit code values
  double seconds = 0;       // wall time to make the stimulus (not part of the content hash)
};

struct ManifestStimulus {
  std::string id;                          // stable id (slug + short hash)
  std::size_t index = 0;                   // position in the protocol's expansion order
  std::uint64_t seed = 0;
  std::map<std::string, double> space;     // coordinates in the protocol's stimulus space
  nlohmann::json params;                   // every resolved parameter, canonical JSON
  int frames = 1;
  double fps = 0;                          // 0 for a still image
  std::vector<ManifestFile> files;
  RenderStats stats;

  // Files of one role in frame order.
  std::vector<const ManifestFile*> filesWithRole(const std::string& role) const;
};

struct Manifest {
  static constexpr int kFormatVersion = 1;
  int formatVersion = kFormatVersion;
  std::string protocolName;
  std::string protocolHash;
  std::string softwareVersion;
  std::string createdUtc;                  // not part of the content hash
  nlohmann::json settings = nlohmann::json::object();  // preview flag, exposure, tone mapping
  std::vector<ManifestStimulus> stimuli;   // in the protocol's expansion order

  const ManifestStimulus* find(const std::string& id) const;
  // SHA-256 over everything but timing: the identity of the stimulus set.
  std::string contentHash() const;
};

nlohmann::json toJson(const Manifest& manifest, bool includeTiming = true);
Manifest manifestFromJson(const nlohmann::json& json, const std::string& file);

// Throws Error("manifest.*") naming the file on a missing, malformed or newer-format manifest.
Manifest readManifest(const std::filesystem::path& file);
void writeManifest(const std::filesystem::path& file, const Manifest& manifest);

struct VerifyProblem {
  std::string stimulusId;
  std::string path;
  std::string problem;  // "missing", "size differs", "hash differs"
};

// Re-hashes every file of the set folder `dir` against the manifest.
std::vector<VerifyProblem> verifyFiles(const std::filesystem::path& dir, const Manifest& manifest);
// Same for one stimulus.
std::vector<VerifyProblem> verifyStimulus(const std::filesystem::path& dir,
                                          const ManifestStimulus& stimulus);

}  // namespace apparatus::stimuli
