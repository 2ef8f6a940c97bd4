// Scratch tables cached by profile hash: the key, memory and disk lookups, damaged files.
#include "materials/scratch_table_cache.hpp"

#include "core/file_io.hpp"
#include "support/run_command.hpp"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace apparatus;
using namespace apparatus::materials;
using Source = ScratchTableLookup::Source;

namespace {

ScratchSimulationSettings quick() {
  ScratchSimulationSettings s;
  s.resolution = 16;
  s.raysPerBin = 64;
  return s;
}

bool sameTable(const ScratchTable& a, const ScratchTable& b) {
  return a.resolution == b.resolution && a.mirror == b.mirror && a.fresnel == b.fresnel &&
         a.gamma == b.gamma && a.lostFraction == b.lostFraction;
}

}  // namespace

TEST_CASE("the scratch table key follows the shape and the simulation settings", "[scratch]") {
  const ScratchSimulationSettings s = quick();
  const std::string key = scratchTableKey(vGrooveProfile(20, 5), s);
  CHECK(key.size() == 64);
  CHECK(scratchTableKey(vGrooveProfile(40, 10), s) == key);  // same shape, twice the size
  CHECK(scratchTableKey(vGrooveProfile(20, 6), s) != key);
  CHECK(scratchTableKey(roundedProfile(20, 5), s) != key);
  for (auto change : {+[](ScratchSimulationSettings& x) { x.resolution = 32; },
                      +[](ScratchSimulationSettings& x) { x.raysPerBin = 128; },
                      +[](ScratchSimulationSettings& x) { x.eta = 0.958; },
                      +[](ScratchSimulationSettings& x) { x.k = 6.69; },
                      +[](ScratchSimulationSettings& x) { x.interreflections = false; },
                      +[](ScratchSimulationSettings& x) { x.maxBounces = 10; }}) {
    ScratchSimulationSettings other = s;
    change(other);
    CHECK(scratchTableKey(vGrooveProfile(20, 5), other) != key);
  }
}

TEST_CASE("scratch tables are simulated once, then found in memory or on disk", "[scratch]") {
  test::TempDir dir("apparatus-scratch-cache");
  const std::filesystem::path cache = dir / "tables";
  const ScratchProfile profile = gaussianProfile(20, 7);
  const ScratchSimulationSettings s = quick();
  clearScratchTableMemoryCache();

  const ScratchTableLookup first = loadOrSimulateScratchTable(profile, s, cache);
  CHECK(first.source == Source::Simulated);
  REQUIRE(first.table);
  CHECK(std::filesystem::is_regular_file(first.file));
  CHECK(first.file.parent_path() == cache);
  CHECK(sameTable(*first.table, simulateScratchTable(profile, s)));

  const ScratchTableLookup second = loadOrSimulateScratchTable(profile, s, cache);
  CHECK(second.source == Source::Memory);
  CHECK(second.table == first.table);

  clearScratchTableMemoryCache();
  const ScratchTableLookup third = loadOrSimulateScratchTable(profile, s, cache);
  CHECK(third.source == Source::Disk);
  CHECK(sameTable(*third.table, *first.table));

  // A damaged file is ignored and rewritten.
  std::string bytes = core::readFile(first.file);
  bytes[bytes.size() / 2] ^= 0x40;
  core::writeFileAtomic(first.file, bytes);
  clearScratchTableMemoryCache();
  const ScratchTableLookup fourth = loadOrSimulateScratchTable(profile, s, cache);
  CHECK(fourth.source == Source::Simulated);
  CHECK(sameTable(*fourth.table, *first.table));
  clearScratchTableMemoryCache();
  CHECK(loadOrSimulateScratchTable(profile, s, cache).source == Source::Disk);

  // Without a disk, the table still comes back.
  clearScratchTableMemoryCache();
  const ScratchTableLookup memoryOnly = loadOrSimulateScratchTable(profile, s, cache, true);
  CHECK(memoryOnly.source == Source::Simulated);
  CHECK(memoryOnly.file.empty());
  clearScratchTableMemoryCache();
}

TEST_CASE("the on-disk table form refuses other keys and truncated files", "[scratch]") {
  const ScratchSimulationSettings s = quick();
  const ScratchProfile profile = vGrooveProfile(20, 8);
  const ScratchTable table = simulateScratchTable(profile, s);
  const std::string key = scratchTableKey(profile, s);
  const std::string bytes = encodeScratchTable(table, key);
  auto back = decodeScratchTable(bytes, key);
  REQUIRE(back);
  CHECK(sameTable(*back, table));
  CHECK_FALSE(decodeScratchTable(bytes, scratchTableKey(vGrooveProfile(20, 9), s)));
  CHECK_FALSE(decodeScratchTable(bytes.substr(0, bytes.size() - 1), key));
  CHECK_FALSE(decodeScratchTable(bytes + "x", key));
  CHECK_FALSE(decodeScratchTable("", key));
}
