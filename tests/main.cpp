// The Catch2 entry point of apparatus_tests.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#include <cstdlib>

namespace {
// Tests build their probe tables themselves, and the CLI they start inherits this: the disk
// cache (renderer/probe_table_cache.hpp) is off unless a test points it at a folder of its own.
const bool kNoDiskCache = [] { return ::setenv("APPARATUS_CACHE_DIR", "off", 1) == 0; }();
}  // namespace
