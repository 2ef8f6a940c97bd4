#include "protocols/yaml_tree.hpp"

#include <catch2/catch.hpp>

#include <string>

using namespace apparatus::protocols;

namespace {

std::optional<YamlNode> parse(const std::string& text, Diagnostics& d) {
  return parseYaml(text, "t.yaml", d);
}

std::string firstProblem(const std::string& text) {
  Diagnostics d;
  auto root = parse(text, d);
  if (d.ok()) return "ok";
  const Diagnostic& x = d.items().front();
  return std::to_string(x.loc.line) + ":" + std::to_string(x.loc.column) + " " + x.code + " " +
         x.message;
}

}  // namespace

TEST_CASE("the tree keeps 1-based positions of keys and values", "[protocols][yaml]") {
  Diagnostics d;
  auto root = parse("a: 1\nb:\n  c: [x, 'y']\n", d);
  REQUIRE(d.ok());
  REQUIRE(root->isMap());
  CHECK(root->keys[1].text == "b");
  CHECK(root->keys[1].line == 2);
  CHECK(root->keys[1].column == 1);
  const YamlNode* c = root->find("b")->find("c");
  REQUIRE(c);
  REQUIRE(c->isSequence());
  CHECK(c->line == 3);
  CHECK(c->column == 6);
  CHECK(c->items[1].value == "y");
  CHECK(c->items[1].column == 10);
  CHECK(c->items[0].plain);
  CHECK_FALSE(c->items[1].plain);
}

TEST_CASE("duplicate keys are reported, the first one is kept", "[protocols][yaml]") {
  Diagnostics d;
  auto root = parse("a: 1\nb: 2\na: 3\nm: {x: 1, x: 2}\n", d);
  REQUIRE(root);
  REQUIRE(d.count() == 2);
  CHECK(d.items()[0].message == "duplicate key 'a'");
  CHECK(d.items()[0].loc.line == 3);
  CHECK(d.items()[0].hint == "'a' is already set at line 1, column 1; keep one of them");
  CHECK(d.items()[1].loc.line == 4);
  CHECK(d.items()[1].loc.column == 11);
  CHECK(root->find("a")->value == "1");
  CHECK(root->find("m")->keys.size() == 1);
}

TEST_CASE("the nesting pre-scan measures flow and block structure", "[protocols][yaml]") {
  CHECK(prescanYaml("a: 1\n", 64).estimatedDepth == 1);
  CHECK(prescanYaml("a:\n  b:\n    c: 1\n", 64).estimatedDepth == 3);
  CHECK(prescanYaml("a: [[1]]\n", 64).estimatedDepth == 3);
  CHECK(prescanYaml("- - - x\n", 64).estimatedDepth == 3);
  // Brackets inside quotes, comments and block scalars are text, not structure.
  CHECK(prescanYaml("a: '[[[['\nb: \"{{{{\" # [[[[\nc: |\n  [[[[[[\n  {{{{{\nd: 1\n", 64)
            .estimatedDepth == 1);
  PrescanResult deep = prescanYaml("x: " + std::string(100, '[') + std::string(100, ']'), 64);
  CHECK_FALSE(deep.ok);
  CHECK(deep.code == "protocol.too-deep");
  CHECK(deep.line == 1);
  CHECK(deep.column == 67);  // the 64th bracket below the top-level map
}

TEST_CASE("hostile YAML is stopped before it costs stack or memory", "[protocols][yaml]") {
  // A million opening brackets: the pre-scan refuses them.
  CHECK(firstProblem(std::string(1000000, '[')).find("protocol.too-deep") != std::string::npos);
  // A sequence at the indentation of its key nests one level without any indentation, so
  // the estimate counts about half of these levels; the exact depth check on the tree (which
  // stops yaml-cpp's recursion at once) catches the rest.
  std::string sameIndent = "a:\n";
  for (int i = 0; i < 50; ++i) sameIndent += std::string(std::size_t(2 * i), ' ') + "- k:\n";
  PrescanResult estimate = prescanYaml(sameIndent, 64);
  CHECK(estimate.ok);
  CHECK(estimate.estimatedDepth < 64);
  CHECK(firstProblem(sameIndent) ==
        "33:65 protocol.too-deep the file nests lists and maps more than 64 levels deep");
  // Self-reference through an alias.
  CHECK(firstProblem("a: &x [1, *x]\n") ==
        "1:11 protocol.alias this alias refers to a list or map that contains it");
  // Exponential alias expansion.
  std::string laughs = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 9; ++i) {
    laughs += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) laughs += (k ? ", *a" : "*a") + std::to_string(i - 1);
    laughs += "]\n";
  }
  CHECK(firstProblem(laughs).find("protocol.too-large the file holds more than 200000 values") !=
        std::string::npos);
}

TEST_CASE("byte-level problems are reported with their position", "[protocols][yaml]") {
  CHECK(firstProblem(std::string("a: 1\nb: x\0y\n", 12)) ==
        "2:5 protocol.binary the file contains a NUL byte: it is not a text file");
  CHECK(firstProblem("a: \xff\n") == "1:4 protocol.encoding invalid UTF-8 (byte 0xff)");
  CHECK(firstProblem("a: \xc0\xaf\n") ==
        "1:4 protocol.encoding invalid UTF-8 (byte 0xc0)");  // overlong
  CHECK(firstProblem("a:\n\tb: 1\n") == "2:1 protocol.tab-indent a tab is used for indentation");
  CHECK(firstProblem("a: |\n  x\n  \ty\nb: [1,\n\t2]\n") == "ok");  // tabs in text and brackets
  CHECK(firstProblem("a: \"caf\xc3\xa9\"  # UTF-8 is fine\n") == "ok");
  CHECK(firstProblem("\xEF\xBB\xBF" "a: 1\n") == "ok");  // byte-order mark
  CHECK(firstProblem("") == "0:0 protocol.empty the file is empty");
  CHECK(firstProblem("a: 1\n---\nb: 2\n") ==
        "2:1 protocol.documents the file holds more than one YAML document");
  CHECK(firstProblem("{a: 1").find("protocol.syntax YAML syntax:") != std::string::npos);
}
