#include "protocols/suggest.hpp"

#include <catch2/catch.hpp>

using namespace apparatus::protocols;

TEST_CASE("edit distance counts insertions, deletions, substitutions and swaps",
          "[protocols][suggest]") {
  CHECK(editDistance("", "") == 0);
  CHECK(editDistance("abc", "abc") == 0);
  CHECK(editDistance("alpha_w", "alpha_ww") == 1);
  CHECK(editDistance("kitten", "sitting") == 3);
  CHECK(editDistance("stimuli", "stimulii") == 1);
  CHECK(editDistance("k_n", "n_k") == 2);
  CHECK(editDistance("ab", "ba") == 1);  // one transposition
  CHECK(editDistance("abc", "") == 3);
}

TEST_CASE("suggestions name a close key or list the allowed ones", "[protocols][suggest]") {
  std::vector<std::string> keys{"alpha_n", "alpha_w", "k_n", "k_w", "fresnel"};
  CHECK(closestMatch("alpha_ww", keys) == "alpha_w");
  CHECK(closestMatch("Fresnel", keys) == "fresnel");
  CHECK(closestMatch("frensel", keys) == "fresnel");
  CHECK(closestMatch("colour", keys).empty());
  CHECK(closestMatch("ratio", {"ratio_n", "k_total"}) == "ratio_n");  // a prefix
  CHECK(suggestion("alpha_ww", keys) == "did you mean 'alpha_w'?");
  CHECK(suggestion("colour", keys) == "expected one of: alpha_n, alpha_w, k_n, k_w, fresnel");
  CHECK(suggestion("x", {}).empty());
}
