#include "core/error.hpp"
#include "core/file_io.hpp"
#include "support/run_command.hpp"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace apparatus::core;
namespace fs = std::filesystem;

TEST_CASE("atomic writes replace the file and leave no temporary behind", "[core][file]") {
  apparatus::test::TempDir dir;
  writeFileAtomic(dir / "a.txt", "first");
  writeFileAtomic(dir / "a.txt", "second");
  CHECK(readFile(dir / "a.txt") == "second");
  int entries = 0;
  for ([[maybe_unused]] auto& e : fs::directory_iterator(dir.path())) ++entries;
  CHECK(entries == 1);
}

TEST_CASE("an uncommitted AtomicFile leaves the target untouched", "[core][file]") {
  apparatus::test::TempDir dir;
  writeFileAtomic(dir / "keep.txt", "old");
  {
    AtomicFile file(dir / "keep.txt");
    writeFileAtomic(file.path(), "half-written");
  }
  CHECK(readFile(dir / "keep.txt") == "old");
  int entries = 0;
  for ([[maybe_unused]] auto& e : fs::directory_iterator(dir.path())) ++entries;
  CHECK(entries == 1);
}

TEST_CASE("readFile names the file and enforces its limit", "[core][file]") {
  apparatus::test::TempDir dir;
  writeFileAtomic(dir / "big.txt", std::string(1000, 'x'));
  try {
    readFile(dir / "big.txt", 100);
    FAIL("expected an error");
  } catch (const Error& e) {
    CHECK(e.code() == "file.too-large");
    CHECK(e.location().file == dir / "big.txt");
  }
  try {
    readFile(dir / "nope.txt");
    FAIL("expected an error");
  } catch (const Error& e) {
    CHECK(e.code() == "file.not-found");
  }
}

TEST_CASE("writing into a missing folder is a clear error", "[core][file]") {
  apparatus::test::TempDir dir;
  try {
    writeFileAtomic(dir / "no/such/folder/x.txt", "x");
    FAIL("expected an error");
  } catch (const Error& e) {
    CHECK(e.code() == "file.write");
    CHECK(e.format().find("no/such/folder/x.txt") != std::string::npos);
  }
}

TEST_CASE("Error formats file:line:col, code and hint", "[core][error]") {
  Error e("protocol.unknown-key", "unknown key 'alpha_ww'", FileLoc{"p.yaml", 12, 5},
          "did you mean 'alpha_w'?");
  CHECK(e.format() ==
        "p.yaml:12:5: error: unknown key 'alpha_ww' [protocol.unknown-key]\n  hint: did you mean "
        "'alpha_w'?");
  CHECK(Error("x.y", "m").format() == "error: m [x.y]");
}
