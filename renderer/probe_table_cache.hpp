// Probe-reflection tables kept on disk between runs (renderer/probe_reflection.hpp).
//
// Building the tables of a material under a probe takes 3 to 5 CPU seconds a lobe; a look at
// one frame (`apparatus render`) spends most of its time there, and every shard of a cluster
// job builds the tables of its own stimuli again. A table depends only on the probe, the view,
// the Fresnel term, the node grid and the lobe, which its key names; it is stored under the
// SHA-256 of that key, with a checksum of the whole file.
//
// The folder: APPARATUS_CACHE_DIR when set ("off" or empty turns the disk cache off), else
// $XDG_CACHE_HOME/apparatus, else $HOME/.cache/apparatus; tables live in its probe-tables/.
// Files are written atomically (a temporary name, then a rename), so processes sharing a
// folder (the shards of a job on a shared file system) never read half a file. Beyond
// kMaxBytes the least recently used files are removed.
//
// The cache never decides a render: ProbeReflection recomputes a few nodes of every table it
// loads and rebuilds a table that differs from them in any bit (a file from another version of
// the table code, or from a machine whose maths library rounds differently). A file that cannot
// be read, fails its checksum or names another key is rebuilt and replaced; a folder that
// cannot be written to costs the next run its tables, never the render. Each such event prints
// one warning on stderr.
#pragma once

#include "core/vec.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace apparatus::renderer::probe_table_cache {

using core::Rgb;

// The layout of the files: a change to it, or to what a key means, bumps this.
constexpr int kFormatVersion = 1;
constexpr std::uint64_t kMaxBytes = 1ull << 30;

// The folder tables are kept in, or nullopt when the disk cache is off.
std::optional<std::filesystem::path> directory();
// Overrides the environment for this process (benchmarks, tests); nullopt turns it off.
void setDirectory(std::optional<std::filesystem::path> dir);
// Back to the environment's choice.
void useEnvironment();

// While one of these is alive (in any thread), load() finds nothing: every table is built, and
// still stored. `plan-cluster` times the set-up a shard's renders do so, since the cluster's
// cache may be cold whatever this machine's holds.
class LoadsSuspended {
 public:
  LoadsSuspended();
  ~LoadsSuspended();
  LoadsSuspended(const LoadsSuspended&) = delete;
  LoadsSuspended& operator=(const LoadsSuspended&) = delete;
};

// The file the table of `key` is kept in, under `dir`.
std::filesystem::path fileFor(const std::filesystem::path& dir, const std::string& key);

// A file's bytes for a table, and back: decode fails (nullopt, with the reason in *why) on any
// damage: a wrong header or version, a short or long payload, a failed checksum.
std::string encode(const std::string& key, std::span<const Rgb> values);
struct Entry {
  std::string key;
  std::vector<Rgb> values;
};
std::optional<Entry> decode(const std::string& bytes, std::string* why);

// The table of `key` with `count` values from the cache, or null where the cache is off or has
// none; a damaged file or one of another key is reported (and counted as rejected).
std::shared_ptr<std::vector<Rgb>> load(const std::string& key, std::size_t count);
// Writes the table of `key`; failures are reported once per process and otherwise ignored.
void store(const std::string& key, std::span<const Rgb> values);
// Reports a loaded table that disagrees with a fresh computation (ProbeReflection's check).
void reject(const std::string& key, const std::string& why);

// What this process's cache did: tables loaded and used, stored, and rejected (damaged, or
// failing the recomputation check).
struct Stats {
  std::uint64_t loaded = 0, stored = 0, rejected = 0, storeFailures = 0;
  std::uint64_t built = 0;  // tables computed (whether or not they could be stored)
};
Stats stats();
void countLoaded();
void countBuilt();
// One line for the user on what the cache did since `before` (a stats() taken earlier): "3 read
// from the disk cache", "3 built, kept in DIR for later runs", ...; empty when no table was
// loaded or built.
std::string describeSince(const Stats& before);

}  // namespace apparatus::renderer::probe_table_cache
