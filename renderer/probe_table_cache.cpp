#include "renderer/probe_table_cache.hpp"

#include "core/error.hpp"
#include "core/file_io.hpp"
#include "core/sha256.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <set>
#include <system_error>

namespace apparatus::renderer::probe_table_cache {
namespace fs = std::filesystem;
namespace {

// A file: a line naming the format, a line with the key, a line with the count, the values as
// little-endian doubles (r, g, b per node), then a line with the SHA-256 of all before it.
constexpr std::string_view kMagic = "apparatus probe table ";
constexpr std::size_t kDigestLine = 7 + 64 + 1;  // "sha256 " + hex + "\n"

std::mutex g_mutex;
bool g_overridden = false;
std::optional<fs::path> g_override;
Stats g_stats;
bool g_storeWarned = false;
std::set<std::string> g_warnedKeys;
std::atomic<int> g_loadsSuspended{0};

void warn(const std::string& message) {
  std::fprintf(stderr, "apparatus: warning: probe table cache: %s\n", message.c_str());
}

std::optional<fs::path> fromEnvironment() {
  if (const char* dir = std::getenv("APPARATUS_CACHE_DIR")) {
    const std::string value = dir;
    if (value.empty() || value == "off") return std::nullopt;
    return fs::path(value);
  }
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
    return fs::path(xdg) / "apparatus";
  if (const char* home = std::getenv("HOME"); home && *home)
    return fs::path(home) / ".cache" / "apparatus";
  return std::nullopt;
}

// Removes the least recently used tables of `dir` while they take more than kMaxBytes.
void prune(const fs::path& dir) {
  struct File {
    fs::file_time_type time;
    std::uintmax_t size;
    fs::path path;
  };
  std::vector<File> files;
  std::uintmax_t total = 0;
  std::error_code ec;
  const auto now = fs::file_time_type::clock::now();
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code e1, e2;
    const auto size = it->file_size(e1);
    const auto time = it->last_write_time(e2);
    if (e1 || e2) continue;
    // A temporary a killed writer left (core::writeFileAtomic's ".NAME.tmp-PID-N"), once no
    // writer can still be busy with it.
    if (it->path().filename().string().find(".table.tmp-") != std::string::npos) {
      if (now - time > std::chrono::hours(24)) fs::remove(it->path(), e1);
      continue;
    }
    if (it->path().extension() != ".table") continue;
    files.push_back({time, size, it->path()});
    total += size;
  }
  if (total <= kMaxBytes) return;
  std::sort(files.begin(), files.end(),
            [](const File& a, const File& b) { return a.time < b.time; });
  for (const File& f : files) {
    if (total <= kMaxBytes) break;
    std::error_code e;
    if (fs::remove(f.path, e)) total -= f.size;
  }
}

}  // namespace

std::optional<fs::path> directory() {
  std::lock_guard lock(g_mutex);
  const std::optional<fs::path> base = g_overridden ? g_override : fromEnvironment();
  if (!base || std::endian::native != std::endian::little) return std::nullopt;
  return *base / "probe-tables";
}

void setDirectory(std::optional<fs::path> dir) {
  std::lock_guard lock(g_mutex);
  g_overridden = true;
  g_override = std::move(dir);
}

void useEnvironment() {
  std::lock_guard lock(g_mutex);
  g_overridden = false;
  g_override.reset();
}

fs::path fileFor(const fs::path& dir, const std::string& key) {
  return dir / (core::sha256Hex(fmt::format("v{} {}", kFormatVersion, key)) + ".table");
}

std::string encode(const std::string& key, std::span<const Rgb> values) {
  std::string out =
      fmt::format("{}{}\nkey {}\nvalues {}\n", kMagic, kFormatVersion, key, values.size());
  const std::size_t header = out.size();
  out.resize(header + values.size() * 3 * sizeof(double));
  char* p = out.data() + header;
  for (const Rgb& v : values)
    for (int c = 0; c < 3; ++c) {
      const double x = v[c];
      std::memcpy(p, &x, sizeof x);
      p += sizeof x;
    }
  out += "sha256 " + core::sha256Hex(out) + "\n";
  return out;
}

std::optional<Entry> decode(const std::string& bytes, std::string* why) {
  auto fail = [&](std::string reason) -> std::optional<Entry> {
    if (why) *why = std::move(reason);
    return std::nullopt;
  };
  if (bytes.size() < kDigestLine || bytes.back() != '\n') return fail("the file is cut short");
  const std::size_t body = bytes.size() - kDigestLine;
  if (bytes.compare(body, 7, "sha256 ") != 0) return fail("the file has no checksum line");
  if (bytes.compare(body + 7, 64, core::sha256Hex(std::string_view(bytes).substr(0, body))) != 0)
    return fail("its checksum does not match its contents");
  // The three header lines.
  std::size_t pos = 0;
  auto line = [&]() -> std::optional<std::string_view> {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos || end > body) return std::nullopt;
    std::string_view l(bytes.data() + pos, end - pos);
    pos = end + 1;
    return l;
  };
  const auto magic = line();
  if (!magic || magic->substr(0, kMagic.size()) != kMagic)
    return fail("it is not a probe table file");
  if (magic->substr(kMagic.size()) != std::to_string(kFormatVersion))
    return fail(
        fmt::format("it is of format {}, not {}", magic->substr(kMagic.size()), kFormatVersion));
  const auto keyLine = line();
  if (!keyLine || keyLine->substr(0, 4) != "key ") return fail("it has no key line");
  const auto countLine = line();
  if (!countLine || countLine->substr(0, 7) != "values ") return fail("it has no count line");
  char* end = nullptr;
  const std::string countText(countLine->substr(7));
  const unsigned long long count = std::strtoull(countText.c_str(), &end, 10);
  if (countText.empty() || *end != '\0') return fail("its count is not a number");
  // Compared by division: count * 24 could wrap around for a count near 2^64.
  const std::size_t bytesOfValues = body - pos, perNode = 3 * sizeof(double);
  if (bytesOfValues % perNode != 0 || count != bytesOfValues / perNode)
    return fail(fmt::format("it holds {} bytes of values, not {} nodes of {} bytes", bytesOfValues,
                            count, perNode));
  Entry e;
  e.key = std::string(keyLine->substr(4));
  e.values.resize(count);
  const char* p = bytes.data() + pos;
  for (Rgb& v : e.values)
    for (int c = 0; c < 3; ++c) {
      double x;
      std::memcpy(&x, p, sizeof x);
      p += sizeof x;
      v[c] = x;
    }
  return e;
}

void reject(const std::string& key, const std::string& why) {
  const auto dir = directory();
  std::lock_guard lock(g_mutex);
  ++g_stats.rejected;
  if (g_warnedKeys.insert(key).second)
    warn(fmt::format("{}: {}; building the table again",
                     dir ? fileFor(*dir, key).string() : std::string("(no folder)"), why));
}

LoadsSuspended::LoadsSuspended() { ++g_loadsSuspended; }
LoadsSuspended::~LoadsSuspended() { --g_loadsSuspended; }

std::shared_ptr<std::vector<Rgb>> load(const std::string& key, std::size_t count) {
  if (g_loadsSuspended.load() > 0) return nullptr;
  const auto dir = directory();
  if (!dir) return nullptr;
  const fs::path file = fileFor(*dir, key);
  std::error_code ec;
  if (!fs::exists(file, ec)) return nullptr;
  std::string bytes;
  try {
    // The largest table (a 513 x 513 grid) takes 6.3 MB; anything far beyond is not one.
    bytes = core::readFile(file, std::size_t(64) << 20);
  } catch (const core::Error& e) {
    reject(key, e.message());
    return nullptr;
  }
  std::string why;
  auto entry = decode(bytes, &why);
  if (!entry) {
    reject(key, why);
    return nullptr;
  }
  if (entry->key != key) {
    reject(key, "it holds the table of another key");
    return nullptr;
  }
  if (entry->values.size() != count) {
    reject(key, fmt::format("it holds {} nodes, not {}", entry->values.size(), count));
    return nullptr;
  }
  // Used now: the last to be removed when the folder outgrows kMaxBytes.
  fs::last_write_time(file, fs::file_time_type::clock::now(), ec);
  return std::make_shared<std::vector<Rgb>>(std::move(entry->values));
}

void countLoaded() {
  std::lock_guard lock(g_mutex);
  ++g_stats.loaded;
}

void countBuilt() {
  std::lock_guard lock(g_mutex);
  ++g_stats.built;
}

std::string describeSince(const Stats& before) {
  const Stats now = stats();
  const std::uint64_t loaded = now.loaded - before.loaded, built = now.built - before.built,
                      stored = now.stored - before.stored,
                      rejected = now.rejected - before.rejected,
                      failed = now.storeFailures - before.storeFailures;
  if (loaded == 0 && built == 0) return {};
  std::vector<std::string> parts;
  if (loaded > 0) parts.push_back(fmt::format("{} read from the disk cache", loaded));
  if (built > 0) {
    std::string b = fmt::format("{} built", built);
    if (rejected > 0)
      b += fmt::format(" ({} of them found damaged or different on disk)", rejected);
    const auto dir = directory();
    if (!dir)
      b += " (the disk cache is off: APPARATUS_CACHE_DIR)";
    else if (stored > 0)
      b += fmt::format(", kept in {} for later runs", dir->string());
    if (dir && failed > 0)
      b += fmt::format("; {} could not be kept in {} (see the warning)", failed, dir->string());
    parts.push_back(std::move(b));
  }
  return fmt::format("{}", fmt::join(parts, "; "));
}

void store(const std::string& key, std::span<const Rgb> values) {
  const auto dir = directory();
  if (!dir) return;
  try {
    core::createDirectories(*dir);
    core::writeFileAtomic(fileFor(*dir, key), encode(key, values));
    prune(*dir);
    std::lock_guard lock(g_mutex);
    ++g_stats.stored;
  } catch (const core::Error& e) {
    std::lock_guard lock(g_mutex);
    ++g_stats.storeFailures;
    if (!g_storeWarned) {
      g_storeWarned = true;
      warn(
          fmt::format("cannot keep tables in {}: {} {}; they are built again in each run (set "
                      "APPARATUS_CACHE_DIR to a writable folder, or to off)",
                      dir->string(), e.location().file, e.message()));
    }
  }
}

Stats stats() {
  std::lock_guard lock(g_mutex);
  return g_stats;
}

}  // namespace apparatus::renderer::probe_table_cache
