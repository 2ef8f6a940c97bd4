// `apparatus render`: what it says about the probe tables, and that a frame rendered from tables
// read back from the disk cache has the bytes of one whose tables were built.
#include "core/exr_io.hpp"
#include "core/file_io.hpp"
#include "support/run_command.hpp"
#include "support/small_probe.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>

using apparatus::test::runApparatus;
namespace core = apparatus::core;

namespace {

// The tiny cluster protocol under Venice at an eighth of each side (written beside it).
std::string tinyProtocol(const apparatus::test::TempDir& dir) {
  core::writeExr(dir / "probe.exr", *apparatus::testing::smallProbe("venice", 8));
  std::string yaml =
      core::readFile(std::string(APPARATUS_TEST_DATA) + "/cluster/tiny-cluster.yaml");
  const std::string from = "envmap: assets/envmaps/venice.exr";
  const auto at = yaml.find(from);
  REQUIRE(at != std::string::npos);
  yaml.replace(at, from.size(), "envmap: probe.exr");
  core::writeFileAtomic(dir / "tiny.yaml", yaml);
  return dir / "tiny.yaml";
}

// Points the disk cache of the commands this test starts at `dir`, and back to off (as the
// suite runs) at the end.
struct CacheDir {
  explicit CacheDir(const std::string& dir) { ::setenv("APPARATUS_CACHE_DIR", dir.c_str(), 1); }
  ~CacheDir() { ::setenv("APPARATUS_CACHE_DIR", "off", 1); }
};

}  // namespace

TEST_CASE(
    "apparatus render says where its probe tables came from and renders the same bytes from the "
    "cache",
    "[apps][cli][probe-table]") {
  apparatus::test::TempDir dir;
  const std::string protocol = tinyProtocol(dir);
  const std::string cache = dir / "cache";
  CacheDir cacheDir(cache);
  auto render = [&](const std::string& out, std::vector<std::string> extra) {
    std::vector<std::string> args{"render", protocol, "--stimulus", "1", "--frame", "2", "--size",
                                  "32x32", "--threads", "1", "-o", dir / out};
    args.insert(args.end(), extra.begin(), extra.end());
    auto r = runApparatus(args);
    INFO(r.out << r.err);
    REQUIRE(r.exitCode == 0);
    return r.out;
  };

  // 32 x 32 is far below auto's bar: the tables are not used, and the command says how to.
  const std::string plain = render("plain.exr", {});
  CHECK_THAT(plain, Catch::Contains("probe tables: not used at this size"));
  CHECK_THAT(plain, Catch::Contains("--probe-table on"));

  // Forced on: built (three lobes: narrow, wide, central) and kept in the folder.
  const std::string built = render("built.exr", {"--probe-table", "on"});
  CHECK_THAT(built, Catch::Contains("probe tables: 3 built, kept in " + cache + "/probe-tables"));
  CHECK_THAT(built, !Catch::Contains("not used"));

  // Again: read from the disk cache, and the frame has the same bytes.
  const std::string loaded = render("loaded.exr", {"--probe-table", "on"});
  CHECK_THAT(loaded, Catch::Contains("probe tables: 3 read from the disk cache"));
  CHECK_THAT(loaded, !Catch::Contains("built"));
  CHECK(core::readFile(dir / "loaded.exr") == core::readFile(dir / "built.exr"));
  CHECK(core::readFile(dir / "loaded.png") == core::readFile(dir / "built.png"));
  // The table changes the estimator, not what it estimates: another image than without it.
  CHECK(core::readFile(dir / "plain.exr") != core::readFile(dir / "built.exr"));

  // Off, whatever the size: nothing is said about tables.
  const std::string off = render("off.exr", {"--probe-table", "off"});
  CHECK_THAT(off, !Catch::Contains("probe tables"));
  auto bad = runApparatus({"render", protocol, "--stimulus", "1", "--probe-table", "maybe", "-o",
                           dir / "bad.exr"});
  CHECK(bad.exitCode != 0);
  CHECK_THAT(bad.err, Catch::Contains("--probe-table"));
}
