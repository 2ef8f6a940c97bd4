// The disk cache of probe-reflection tables (renderer/probe_table_cache.hpp): a table comes
// back to the bit, and a damaged file, a file of other values and a folder that cannot be
// written to each cost a rebuild, never a wrong table or a failed render.
#include "renderer/probe_table_cache.hpp"

#include "core/file_io.hpp"
#include "core/sha256.hpp"
#include "materials/hazy_gloss.hpp"
#include "renderer/probe_reflection.hpp"
#include "support/run_command.hpp"
#include "support/small_probe.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <optional>
#include <vector>

using namespace apparatus;
using namespace apparatus::renderer;
using core::Rgb;
using core::Vec3;
namespace fs = std::filesystem;
namespace cache = apparatus::renderer::probe_table_cache;

namespace {

EnvironmentLight smallVenice() {
  return EnvironmentLight(*testing::smallProbe("venice", 8), 1, "venice / 8");
}

materials::HazyGloss material() {
  materials::HazyGlossParams p;
  p.alphaN = 0.0396;
  p.alphaW = 0.2;
  p.kN = 0.95 / 6;
  p.kW = 0.95 * 5 / 6;
  return materials::HazyGloss(p);
}

// Every lobe's table, node by node.
std::vector<std::vector<Rgb>> tablesOf(const ProbeReflection& t) {
  std::vector<std::vector<Rgb>> out(std::size_t(t.lobeCount()));
  for (int l = 0; l < t.lobeCount(); ++l)
    for (int node = 0; node < t.resolution() * t.resolution(); ++node)
      out[std::size_t(l)].push_back(t.table(l, node));
  return out;
}

bool sameBits(const std::vector<std::vector<Rgb>>& a, const std::vector<std::vector<Rgb>>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t l = 0; l < a.size(); ++l) {
    if (a[l].size() != b[l].size()) return false;
    for (std::size_t i = 0; i < a[l].size(); ++i)
      if (std::memcmp(&a[l][i], &b[l][i], sizeof(Rgb)) != 0) return false;
  }
  return true;
}

std::vector<fs::path> tableFiles(const fs::path& dir) {
  std::vector<fs::path> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".table") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

// Restores the environment's choice of folder when a test ends.
struct CacheFolder {
  explicit CacheFolder(std::optional<fs::path> dir) { cache::setDirectory(std::move(dir)); }
  ~CacheFolder() {
    cache::useEnvironment();
    ProbeReflection::clearCache();
  }
};

}  // namespace

TEST_CASE("a table file decodes to what was encoded, and any damage is named",
          "[renderer][probe-table][cache]") {
  const std::vector<Rgb> values{{1, 2, 3}, {0.1, -0.0, 5e-300}, {1e300, 4, 0.5}};
  const std::string bytes = cache::encode("some key", values);
  std::string why;
  const auto entry = cache::decode(bytes, &why);
  REQUIRE(entry);
  CHECK(entry->key == "some key");
  REQUIRE(entry->values.size() == 3);
  CHECK(std::memcmp(entry->values.data(), values.data(), 3 * sizeof(Rgb)) == 0);

  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 1;
  CHECK_FALSE(cache::decode(flipped, &why));
  CHECK(why == "its checksum does not match its contents");
  CHECK_FALSE(cache::decode(bytes.substr(0, bytes.size() - 9), &why));
  CHECK_FALSE(cache::decode("", &why));
  CHECK(why == "the file is cut short");
  CHECK_FALSE(cache::decode(std::string(200, 'x') + "\n", &why));
  CHECK(why == "the file has no checksum line");
  // A count that does not match the values, even one whose byte count wraps around 2^64, is
  // refused with a valid checksum too.
  auto withCount = [&](const std::string& count) {
    std::string b = bytes.substr(0, bytes.size() - 72);
    const std::size_t at = b.find("values 3\n");
    b.replace(at, 9, "values " + count + "\n");
    return b + "sha256 " + core::sha256Hex(b) + "\n";
  };
  CHECK_FALSE(cache::decode(withCount("4"), &why));
  CHECK(why == "it holds 72 bytes of values, not 4 nodes of 24 bytes");
  // 2^61 + 3 nodes of 24 bytes are 72 bytes modulo 2^64.
  CHECK_FALSE(cache::decode(withCount("2305843009213693955"), &why));
  CHECK(why == "it holds 72 bytes of values, not 2305843009213693955 nodes of 24 bytes");
  // Another format version is refused even with a valid checksum.
  std::string body = bytes.substr(0, bytes.size() - 72);
  body.replace(body.find("table 1"), 7, "table 9");
  const std::string other = body + "sha256 " + core::sha256Hex(body) + "\n";
  CHECK_FALSE(cache::decode(other, &why));
  CHECK(why == "it is of format 9, not 1");
}

TEST_CASE("tables come back from the disk cache to the bit, and bad files are rebuilt",
          "[renderer][probe-table][cache]") {
  test::TempDir dir;
  const fs::path folder = fs::path(dir.path()) / "cache";
  CacheFolder use(folder);
  const fs::path tables = folder / "probe-tables";
  const EnvironmentLight env = smallVenice();
  const materials::HazyGloss m = material();
  const Vec3 wo = normalize(Vec3{0.1, 0.2, 1});

  ProbeReflection::clearCache();
  const cache::Stats s0 = cache::stats();
  std::vector<std::vector<Rgb>> built;
  {
    ProbeReflection t(env, wo, *m.wardLobes());
    built = tablesOf(t);
  }
  const int lobes = int(built.size());
  REQUIRE(lobes == 3);
  const cache::Stats s1 = cache::stats();
  CHECK(s1.stored - s0.stored == std::uint64_t(lobes));
  CHECK(s1.loaded == s0.loaded);
  CHECK(s1.built - s0.built == std::uint64_t(lobes));
  CHECK(cache::describeSince(s0) ==
        "3 built, kept in " + tables.string() + " for later runs");
  CHECK(cache::describeSince(s1).empty());
  const std::vector<fs::path> files = tableFiles(tables);
  REQUIRE(files.size() == std::size_t(lobes));

  SECTION("a second process's renderer loads them: the same bits, nothing built") {
    ProbeReflection::clearCache();
    ProbeReflection t(env, wo, *m.wardLobes());
    const cache::Stats s2 = cache::stats();
    CHECK(s2.loaded - s1.loaded == std::uint64_t(lobes));
    CHECK(s2.stored == s1.stored);
    CHECK(s2.rejected == s1.rejected);
    CHECK(s2.built == s1.built);
    CHECK(cache::describeSince(s1) == "3 read from the disk cache");
    CHECK(sameBits(tablesOf(t), built));
  }

  SECTION("with loads suspended (plan-cluster timing a build) they are built, and stored again") {
    ProbeReflection::clearCache();
    {
      const cache::LoadsSuspended suspended;
      ProbeReflection t(env, wo, *m.wardLobes());
      CHECK(sameBits(tablesOf(t), built));
    }
    const cache::Stats s2 = cache::stats();
    CHECK(s2.loaded == s1.loaded);
    CHECK(s2.rejected == s1.rejected);
    CHECK(s2.stored - s1.stored == std::uint64_t(lobes));
    // Once it is gone, the files are read again.
    ProbeReflection::clearCache();
    ProbeReflection again(env, wo, *m.wardLobes());
    CHECK(cache::stats().loaded - s2.loaded == std::uint64_t(lobes));
  }

  SECTION("a damaged file is rejected, rebuilt and replaced") {
    std::string bytes = core::readFile(files[0]);
    bytes[bytes.size() / 2] ^= 0x10;
    core::writeFileAtomic(files[0], bytes);
    ProbeReflection::clearCache();
    ProbeReflection t(env, wo, *m.wardLobes());
    const cache::Stats s2 = cache::stats();
    CHECK(s2.rejected - s1.rejected == 1);
    CHECK(s2.loaded - s1.loaded == std::uint64_t(lobes - 1));
    CHECK(s2.stored - s1.stored == 1);
    CHECK(cache::describeSince(s1) ==
          "2 read from the disk cache; 1 built (1 of them found damaged or different on disk), "
          "kept in " + tables.string() + " for later runs");
    CHECK(sameBits(tablesOf(t), built));
    std::string why;
    CHECK(cache::decode(core::readFile(files[0]), &why));
  }

  SECTION("a whole, valid file of other values fails the recomputation check") {
    // What a table of another version of the code, or of another machine's arithmetic, looks
    // like: the right key and a checksum that matches, values that differ in the last bits.
    for (const fs::path& file : files) {
      auto entry = cache::decode(core::readFile(file), nullptr);
      REQUIRE(entry);
      for (Rgb& v : entry->values) v = v * (1 + 1e-13);
      core::writeFileAtomic(file, cache::encode(entry->key, entry->values));
    }
    ProbeReflection::clearCache();
    ProbeReflection t(env, wo, *m.wardLobes());
    const cache::Stats s2 = cache::stats();
    CHECK(s2.rejected - s1.rejected == std::uint64_t(lobes));
    CHECK(s2.loaded == s1.loaded);
    CHECK(s2.stored - s1.stored == std::uint64_t(lobes));
    CHECK(sameBits(tablesOf(t), built));
  }

  SECTION("a file of another key under this key's name is not used") {
    auto entry = cache::decode(core::readFile(files[0]), nullptr);
    REQUIRE(entry);
    core::writeFileAtomic(files[0], cache::encode(entry->key + " other", entry->values));
    ProbeReflection::clearCache();
    ProbeReflection t(env, wo, *m.wardLobes());
    CHECK(cache::stats().rejected - s1.rejected == 1);
    CHECK(sameBits(tablesOf(t), built));
  }
}

TEST_CASE("a cache folder that cannot be made costs the tables, not the table",
          "[renderer][probe-table][cache]") {
  test::TempDir dir;
  // A folder under a plain file cannot be created, whoever runs the test.
  const fs::path blocker = fs::path(dir.path()) / "file";
  core::writeFileAtomic(blocker, "not a folder");
  CacheFolder use(blocker / "cache");
  const EnvironmentLight env = smallVenice();
  const materials::HazyGloss m = material();
  ProbeReflection::clearCache();
  const cache::Stats s0 = cache::stats();
  std::vector<std::vector<Rgb>> withFailure;
  {
    ProbeReflection t(env, Vec3{0, 0, 1}, *m.wardLobes());
    withFailure = tablesOf(t);
  }
  const cache::Stats s1 = cache::stats();
  CHECK(s1.storeFailures - s0.storeFailures == 3);
  CHECK(s1.stored == s0.stored);
  CHECK(cache::describeSince(s0) == "3 built; 3 could not be kept in " +
                                        (blocker / "cache" / "probe-tables").string() +
                                        " (see the warning)");

  cache::setDirectory(std::nullopt);
  ProbeReflection::clearCache();
  ProbeReflection t(env, Vec3{0, 0, 1}, *m.wardLobes());
  CHECK(sameBits(tablesOf(t), withFailure));
  CHECK(cache::stats().storeFailures == s1.storeFailures);  // off: nothing is tried
  CHECK(cache::describeSince(s1) == "3 built (the disk cache is off: APPARATUS_CACHE_DIR)");
}
