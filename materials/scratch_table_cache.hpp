// Scratch tables cached in memory and on disk, keyed by the profile's shape and the
// simulation settings (docs/scratches.md, "Table cache").
//
// The key is the SHA-256 of the normalised profile shape (scratch_profile.hpp), the table
// resolution, rays per bin, Fresnel index, inter-reflection flag, bounce limit and the
// simulation's version; the file is <dir>/scratch-<first 24 hex digits of the key>.table.
// A file whose header, key, size or checksum does not match is ignored and rewritten. A cache
// folder that cannot be created or written costs only the time to simulate again: the table is
// still returned.
//
// Where the cache lives: an explicit folder when the caller gives one; otherwise
// $APPARATUS_CACHE_DIR/scratch-tables, else $XDG_CACHE_HOME/apparatus/scratch-tables, else
// $HOME/.cache/apparatus/scratch-tables; with none of them set, tables stay in memory.
#pragma once

#include "materials/scratch_simulation.hpp"

#include <filesystem>
#include <memory>
#include <string>

namespace apparatus::materials {

inline constexpr int kScratchSimulationVersion = 2;

std::string scratchTableKey(const ScratchProfile& profile,
                            const ScratchSimulationSettings& settings);

// The default cache folder described above, or an empty path.
std::filesystem::path defaultScratchCacheDir();

struct ScratchTableLookup {
  std::shared_ptr<const ScratchTable> table;
  enum class Source { Memory, Disk, Simulated } source = Source::Simulated;
  std::filesystem::path file;  // the cache file used or written (empty without a folder)
  double seconds = 0;          // time spent simulating (0 when found)
};

// The table for (profile, settings): from this process's memory, else from `cacheDir` (empty:
// defaultScratchCacheDir()), else simulated and stored in both. Thread safe: concurrent
// requests for the same key simulate once. `noDisk` keeps the disk out of it.
ScratchTableLookup loadOrSimulateScratchTable(const ScratchProfile& profile,
                                              const ScratchSimulationSettings& settings,
                                              const std::filesystem::path& cacheDir = {},
                                              bool noDisk = false);

// The on-disk form. readScratchTable returns nullptr when the file is missing, of another key,
// or damaged.
std::string encodeScratchTable(const ScratchTable& table, const std::string& key);
std::shared_ptr<ScratchTable> decodeScratchTable(const std::string& bytes, const std::string& key);

// Forgets the in-memory tables (tests).
void clearScratchTableMemoryCache();

}  // namespace apparatus::materials
