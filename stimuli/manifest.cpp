#include "stimuli/manifest.hpp"

#include "core/error.hpp"
#include "core/file_io.hpp"
#include "core/sha256.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace apparatus::stimuli {
namespace fs = std::filesystem;
using nlohmann::json;

std::vector<const ManifestFile*> ManifestStimulus::filesWithRole(const std::string& role) const {
  std::vector<const ManifestFile*> out;
  for (const auto& f : files)
    if (f.role == role) out.push_back(&f);
  std::stable_sort(out.begin(), out.end(), [](const ManifestFile* a, const ManifestFile* b) {
    return a->frame < b->frame;
  });
  return out;
}

const ManifestStimulus* Manifest::find(const std::string& id) const {
  for (const auto& s : stimuli)
    if (s.id == id) return &s;
  return nullptr;
}

std::string Manifest::contentHash() const { return core::sha256Hex(toJson(*this, false).dump()); }

json toJson(const Manifest& m, bool includeTiming) {
  json stimuli = json::array();
  for (const auto& s : m.stimuli) {
    json files = json::array();
    for (const auto& f : s.files)
      files.push_back({{"path", f.path}, {"role", f.role}, {"frame", f.frame},
                       {"sha256", f.sha256}, {"bytes", f.bytes}});
    json stats = {
        {"mean_spp", s.stats.meanSpp}, {"max_spp", s.stats.maxSpp}, {"noise", s.stats.noise}};
    if (includeTiming) stats["seconds"] = s.stats.seconds;
    // Seeds are written as strings: JSON readers in other languages lose bits above 2^53.
    stimuli.push_back({{"id", s.id},
                       {"index", s.index},
                       {"seed", std::to_string(s.seed)},
                       {"space", s.space},
                       {"params", s.params},
                       {"frames", s.frames},
                       {"fps", s.fps},
                       {"files", files},
                       {"stats", stats}});
  }
  json out = {{"format_version", m.formatVersion}, {"protocol_name", m.protocolName},
              {"protocol_hash", m.protocolHash},   {"software_version", m.softwareVersion},
              {"settings", m.settings},            {"stimuli", stimuli}};
  if (includeTiming) out["created_utc"] = m.createdUtc;
  return out;
}

Manifest manifestFromJson(const json& j, const std::string& file) {
  try {
    Manifest m;
    m.formatVersion = j.at("format_version").get<int>();
    if (m.formatVersion > Manifest::kFormatVersion)
      throw core::Error(
          "manifest.newer-format",
          fmt::format("manifest format {} is newer than this apparatus understands ({})",
                      m.formatVersion, Manifest::kFormatVersion),
          core::FileLoc{file}, "use a newer apparatus to read this stimulus set");
    m.protocolName = j.at("protocol_name").get<std::string>();
    m.protocolHash = j.at("protocol_hash").get<std::string>();
    m.softwareVersion = j.at("software_version").get<std::string>();
    m.createdUtc = j.value("created_utc", "");
    m.settings = j.value("settings", json::object());
    for (const auto& s : j.at("stimuli")) {
      ManifestStimulus st;
      st.id = s.at("id").get<std::string>();
      st.index = s.at("index").get<std::size_t>();
      st.seed = std::stoull(s.at("seed").get<std::string>());
      st.space = s.at("space").get<std::map<std::string, double>>();
      st.params = s.at("params");
      st.frames = s.at("frames").get<int>();
      st.fps = s.at("fps").get<double>();
      for (const auto& f : s.at("files"))
        st.files.push_back({f.at("path").get<std::string>(), f.at("role").get<std::string>(),
                            f.at("frame").get<int>(), f.at("sha256").get<std::string>(),
                            f.at("bytes").get<std::uint64_t>()});
      const json& stats = s.at("stats");
      st.stats.meanSpp = stats.at("mean_spp").get<double>();
      st.stats.maxSpp = stats.at("max_spp").get<double>();
      st.stats.noise = stats.at("noise").get<double>();
      st.stats.seconds = stats.value("seconds", 0.0);
      m.stimuli.push_back(std::move(st));
    }
    return m;
  } catch (const core::Error&) {
    throw;
  } catch (const std::exception& e) {
    throw core::Error("manifest.malformed", fmt::format("malformed manifest: {}", e.what()),
                      core::FileLoc{file}, "regenerate the stimulus set with `apparatus generate`");
  }
}

Manifest readManifest(const fs::path& file) {
  std::string text = core::readFile(file, std::size_t(256) << 20);
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded())
    throw core::Error("manifest.malformed", "manifest is not valid JSON",
                      core::FileLoc{file.string()},
                      "regenerate the stimulus set with `apparatus generate`");
  return manifestFromJson(j, file.string());
}

void writeManifest(const fs::path& file, const Manifest& manifest) {
  core::writeFileAtomic(file, toJson(manifest).dump(2) + "\n");
}

std::vector<VerifyProblem> verifyStimulus(const fs::path& dir, const ManifestStimulus& s) {
  std::vector<VerifyProblem> problems;
  for (const auto& f : s.files) {
    fs::path path = dir / f.path;
    std::error_code ec;
    auto size = fs::file_size(path, ec);
    if (ec) {
      problems.push_back({s.id, f.path, "missing"});
      continue;
    }
    if (size != f.bytes) {
      problems.push_back(
          {s.id, f.path, fmt::format("size differs ({} bytes, manifest says {})", size, f.bytes)});
      continue;
    }
    if (core::sha256FileHex(path) != f.sha256) problems.push_back({s.id, f.path, "hash differs"});
  }
  return problems;
}

std::vector<VerifyProblem> verifyFiles(const fs::path& dir, const Manifest& manifest) {
  std::vector<VerifyProblem> problems;
  for (const auto& s : manifest.stimuli) {
    auto p = verifyStimulus(dir, s);
    problems.insert(problems.end(), p.begin(), p.end());
  }
  return problems;
}

}  // namespace apparatus::stimuli
