// File references of a protocol: resolution, confinement and existence.
#include "protocols/stimulus_template.hpp"
#include "protocols/suggest.hpp"

#include <fmt/format.h>

#include <system_error>

namespace apparatus::protocols {

namespace fs = std::filesystem;

namespace {

bool within(const fs::path& path, const fs::path& folder) {
  if (folder.empty()) return false;
  auto p = path.begin();
  for (auto f = folder.begin(); f != folder.end(); ++f, ++p) {
    if (f->empty()) continue;  // a trailing separator
    if (p == path.end() || *p != *f) return false;
  }
  return true;
}

fs::path canonicalOrNormal(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal() : c;
}

// A close file name in the same folder, for the hint.
std::string nearbyName(const fs::path& missing) {
  std::error_code ec;
  fs::path dir = missing.parent_path();
  if (!fs::is_directory(dir, ec)) return {};
  std::vector<std::string> names;
  fs::directory_iterator it(dir, ec), end;
  for (int n = 0; !ec && it != end && n < 2000; it.increment(ec), ++n)
    names.push_back(it->path().filename().string());
  return closestMatch(missing.filename().string(), names);
}

}  // namespace

std::optional<Problem> PathContext::resolve(const std::string& written, fs::path& resolved) const {
  if (written.empty())
    return Problem{"protocol.path", "the file name is empty", "give the path of a file"};
  fs::path full;
  fs::path given(written);
  bool asset = written.rfind("assets/", 0) == 0;
  if (given.is_absolute()) full = given;
  else if (asset) full = assetsDir / written.substr(7);
  else full = folder / given;
  fs::path canon = canonicalOrNormal(full);

  if (!allowOutside && !within(canon, canonicalOrNormal(folder)) &&
      !within(canon, canonicalOrNormal(assetsDir))) {
    return Problem{"protocol.path-outside",
                   fmt::format("'{}' is outside the protocol's folder and the assets folder",
                               written),
                   fmt::format("copy the file into {} (or reference the shipped assets as "
                               "assets/...), or pass --allow-outside-paths to allow it",
                               folder.string())};
  }
  if (checkFiles) {
    std::error_code ec;
    fs::file_status status = fs::status(canon, ec);
    if (ec || !fs::exists(status)) {
      std::string close = nearbyName(canon);
      std::string hint =
          close.empty() ? fmt::format("looked for {}; {}", canon.string(),
                                      asset ? "assets/... paths start at the project's "
                                              "assets folder"
                                            : "relative paths start at the protocol's folder")
                        : fmt::format("did you mean '{}'? (looked for {})", close, canon.string());
      return Problem{"protocol.file-not-found", fmt::format("file '{}' does not exist", written),
                     hint};
    }
    if (!fs::is_regular_file(status))
      return Problem{"protocol.not-a-file", fmt::format("'{}' is not a regular file", written),
                     "name a file, not a folder or device"};
  }
  resolved = canon;
  return std::nullopt;
}

bool TextTemplate::isConstant() const {
  for (const auto& p : pieces)
    if (p.variable >= 0) return false;
  return true;
}

std::string TextTemplate::canonical() const {
  std::string out;
  for (const auto& p : pieces) out += p.text;  // variable pieces keep their "${name}" text
  return out;
}

}  // namespace apparatus::protocols
