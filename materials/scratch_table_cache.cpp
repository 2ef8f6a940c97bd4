#include "materials/scratch_table_cache.hpp"

#include "core/error.hpp"
#include "core/file_io.hpp"
#include "core/rng.hpp"
#include "core/sha256.hpp"

#include <fmt/format.h>

#include <bit>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>

namespace apparatus::materials {
namespace fs = std::filesystem;
namespace {

static_assert(std::endian::native == std::endian::little,
              "the scratch table format is little-endian");

constexpr char kMagic[8] = {'A', 'P', 'S', 'C', 'R', 'T', '0', '1'};

struct MemoryCache {
  std::mutex mutex;  // held while a table is simulated: a second request waits for it
  std::map<std::string, std::shared_ptr<const ScratchTable>> tables;
};
MemoryCache& memoryCache() {
  static MemoryCache cache;
  return cache;
}

void putU32(std::string& out, std::uint32_t v) {
  out.append(reinterpret_cast<const char*>(&v), 4);
}
void putU64(std::string& out, std::uint64_t v) {
  out.append(reinterpret_cast<const char*>(&v), 8);
}

}  // namespace

std::string scratchTableKey(const ScratchProfile& profile, const ScratchSimulationSettings& s) {
  return core::sha256Hex(fmt::format("scratch-table/{};{};{};{};{:.17g};{:.17g};{};{}",
                                     kScratchSimulationVersion, profileShapeHash(profile),
                                     s.resolution, s.raysPerBin, s.eta, s.k,
                                     s.interreflections ? 1 : 0, s.maxBounces));
}

fs::path defaultScratchCacheDir() {
  if (const char* dir = std::getenv("APPARATUS_CACHE_DIR"); dir && *dir)
    return fs::path(dir) / "scratch-tables";
  if (const char* dir = std::getenv("XDG_CACHE_HOME"); dir && *dir)
    return fs::path(dir) / "apparatus" / "scratch-tables";
  if (const char* home = std::getenv("HOME"); home && *home)
    return fs::path(home) / ".cache" / "apparatus" / "scratch-tables";
  return {};
}

std::string encodeScratchTable(const ScratchTable& table, const std::string& key) {
  const std::size_t cells = std::size_t(table.resolution) * std::size_t(table.resolution);
  APPARATUS_CHECK_EQ(table.mirror.size(), cells);
  APPARATUS_CHECK_EQ(table.fresnel.size(), cells);
  APPARATUS_CHECK_EQ(table.gamma.size(), cells);
  std::string out(kMagic, sizeof kMagic);
  putU32(out, std::uint32_t(table.resolution));
  putU32(out, std::uint32_t(key.size()));
  out += key;
  for (const auto* ch : {&table.mirror, &table.fresnel, &table.gamma})
    out.append(reinterpret_cast<const char*>(ch->data()), cells * sizeof(float));
  std::uint64_t lost;
  std::memcpy(&lost, &table.lostFraction, 8);
  putU64(out, lost);
  putU64(out, core::hash64(out));
  return out;
}

std::shared_ptr<ScratchTable> decodeScratchTable(const std::string& bytes, const std::string& key) {
  const std::size_t head = sizeof kMagic + 8;
  if (bytes.size() < head + key.size() + 16) return nullptr;
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) return nullptr;
  std::uint32_t n, keyLength;
  std::memcpy(&n, bytes.data() + 8, 4);
  std::memcpy(&keyLength, bytes.data() + 12, 4);
  if (n < 2 || n > 4096 || keyLength != key.size()) return nullptr;
  if (bytes.compare(head, keyLength, key) != 0) return nullptr;
  const std::size_t cells = std::size_t(n) * n;
  const std::size_t expected = head + keyLength + 3 * cells * sizeof(float) + 16;
  if (bytes.size() != expected) return nullptr;
  std::uint64_t checksum;
  std::memcpy(&checksum, bytes.data() + expected - 8, 8);
  if (checksum != core::hash64(std::string_view(bytes.data(), expected - 8))) return nullptr;
  auto table = std::make_shared<ScratchTable>();
  table->resolution = int(n);
  const char* p = bytes.data() + head + keyLength;
  for (auto* ch : {&table->mirror, &table->fresnel, &table->gamma}) {
    ch->resize(cells);
    std::memcpy(ch->data(), p, cells * sizeof(float));
    p += cells * sizeof(float);
  }
  std::memcpy(&table->lostFraction, p, 8);
  return table;
}

ScratchTableLookup loadOrSimulateScratchTable(const ScratchProfile& profile,
                                              const ScratchSimulationSettings& settings,
                                              const fs::path& cacheDir, bool noDisk) {
  const std::string key = scratchTableKey(profile, settings);
  ScratchTableLookup result;
  MemoryCache& cache = memoryCache();
  std::lock_guard<std::mutex> lock(cache.mutex);
  if (auto it = cache.tables.find(key); it != cache.tables.end()) {
    result.table = it->second;
    result.source = ScratchTableLookup::Source::Memory;
    return result;
  }
  fs::path dir = noDisk ? fs::path() : (cacheDir.empty() ? defaultScratchCacheDir() : cacheDir);
  if (!dir.empty()) {
    result.file = dir / fmt::format("scratch-{}.table", key.substr(0, 24));
    std::error_code ec;
    if (fs::is_regular_file(result.file, ec)) {
      try {
        if (auto table =
                decodeScratchTable(core::readFile(result.file, std::size_t(64) << 20), key)) {
          cache.tables[key] = table;
          result.table = std::move(table);
          result.source = ScratchTableLookup::Source::Disk;
          return result;
        }
      } catch (const core::Error&) {
        // Unreadable: simulate and try to write it again below.
      }
    }
  }
  auto start = std::chrono::steady_clock::now();
  auto table = std::make_shared<ScratchTable>(simulateScratchTable(profile, settings));
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!dir.empty()) {
    try {
      core::createDirectories(dir);
      core::writeFileAtomic(result.file, encodeScratchTable(*table, key));
    } catch (const core::Error&) {
      result.file.clear();  // a read-only or full cache only costs the simulation next time
    }
  }
  cache.tables[key] = table;
  result.table = std::move(table);
  result.source = ScratchTableLookup::Source::Simulated;
  return result;
}

void clearScratchTableMemoryCache() {
  MemoryCache& cache = memoryCache();
  std::lock_guard<std::mutex> lock(cache.mutex);
  cache.tables.clear();
}

}  // namespace apparatus::materials
