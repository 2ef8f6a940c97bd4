#include "protocols/expression.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

using namespace apparatus::protocols;

namespace {

Expression parseOk(const std::string& text) {
  Expression::ParseError error;
  auto e = Expression::parse(text, &error);
  INFO(text << " -> " << error.message);
  REQUIRE(e.has_value());
  return *e;
}

Expression::ParseError parseFails(const std::string& text) {
  Expression::ParseError error;
  auto e = Expression::parse(text, &error);
  INFO(text);
  REQUIRE_FALSE(e.has_value());
  return error;
}

double evalWith(const std::string& text, const std::vector<std::pair<std::string, double>>& vars) {
  Expression e = parseOk(text);
  std::vector<double> values;
  std::vector<std::size_t> slots;
  for (const auto& name : e.names()) {
    std::size_t i = 0;
    while (i < vars.size() && vars[i].first != name) ++i;
    REQUIRE(i < vars.size());
    slots.push_back(values.size());
    values.push_back(vars[i].second);
  }
  e.bind(slots);
  return e.evaluate(values);
}

}  // namespace

TEST_CASE("expressions follow arithmetic precedence and associativity", "[protocols][expression]") {
  CHECK(parseOk("1 + 2 * 3").evaluateConstant() == 7);
  CHECK(parseOk("(1 + 2) * 3").evaluateConstant() == 9);
  CHECK(parseOk("8 / 4 / 2").evaluateConstant() == 1);     // left to right
  CHECK(parseOk("10 - 4 - 3").evaluateConstant() == 3);
  CHECK(parseOk("-2 * -3").evaluateConstant() == 6);
  CHECK(parseOk("--2").evaluateConstant() == 2);
  CHECK(parseOk("1/6").evaluateConstant() == 1.0 / 6.0);  // bit-exact IEEE division
  CHECK(parseOk(".5e1").evaluateConstant() == 5);
  CHECK(parseOk("  2.5E-1  ").evaluateConstant() == 0.25);
}

TEST_CASE("expressions of variables evaluate like the same C++ arithmetic",
          "[protocols][expression]") {
  for (double r : {1.0 / 6, 2.0 / 6, 0.5, 4.0 / 6, 5.0 / 6}) {
    double kTotal = 0.95;
    CHECK(evalWith("(1 - ratio_n) * k_total", {{"ratio_n", r}, {"k_total", kTotal}}) ==
          (1 - r) * kTotal);
    CHECK(evalWith("ratio_n * k_total", {{"ratio_n", r}, {"k_total", kTotal}}) == r * kTotal);
  }
  Expression e = parseOk("a + a * b");
  CHECK(e.names() == std::vector<std::string>{"a", "b"});  // each name once, in first-use order
  CHECK(e.nameOffset(1) == 8);
}

TEST_CASE("canonical text re-parses to the same evaluation", "[protocols][expression]") {
  const char* cases[][2] = {
      {"(1-ratio_n)*k_total", "(1 - ratio_n) * k_total"},
      {"a-(b-c)", "a - (b - c)"},
      {"(a-b)-c", "a - b - c"},
      {"a/(b*c)", "a / (b * c)"},
      {"-(a+b)", "-(a + b)"},
      {"-a*b", "-a * b"},
      {"((((x))))", "x"},
      {"0.50", "0.5"},
      {"1e-7", "1e-07"},
  };
  for (const auto& c : cases) {
    Expression e = parseOk(c[0]);
    CHECK(e.canonical() == c[1]);
    CHECK(parseOk(e.canonical()).canonical() == c[1]);
  }
  // a + (b + c) and (a + b) + c round differently in floating point: the parentheses stay.
  CHECK(parseOk("a + (b + c)").canonical() == "a + (b + c)");
  double viaText =
      evalWith(parseOk("x + (y + z)").canonical(), {{"x", 0.1}, {"y", 0.2}, {"z", 0.3}});
  CHECK(viaText == 0.1 + (0.2 + 0.3));
}

TEST_CASE("malformed expressions are refused with the offending position",
          "[protocols][expression]") {
  auto e1 = parseFails("(1 - ratio_n * 0.95");
  CHECK(e1.message == "'(' is never closed");
  CHECK(e1.offset == 0);
  auto e2 = parseFails("ratio_n ** 0.5");
  CHECK(e2.message == "a value is missing before '*'");
  CHECK(e2.offset == 9);
  auto e3 = parseFails("sqrt(x)");
  CHECK(e3.message == "'sqrt(...)': expressions have no functions");
  auto e4 = parseFails("2 + ");
  CHECK(e4.message == "the expression ends where a value is expected");
  auto e5 = parseFails("1 + 2)");
  CHECK(e5.message == "unbalanced ')'");
  CHECK(e5.offset == 5);
  CHECK(parseFails("").message == "the expression is empty");
  CHECK(parseFails("3x").message == "a number cannot be followed directly by 'x'");
  CHECK(parseFails("a ^ 2").message.find("unexpected '^'") == 0);
  CHECK(parseFails("1e999").message == "this number is too large");
  CHECK(parseFails("x; rm -rf /").offset == 1);
}

TEST_CASE("expression parsing is bounded", "[protocols][expression]") {
  // Nesting beyond the limit is refused without recursing further.
  std::string deep(100000, '(');
  deep += "1";
  deep += std::string(100000, ')');
  CHECK(parseFails(deep).message.find("longer than") != std::string::npos);
  std::string nested = std::string(65, '(') + "1" + std::string(65, ')');
  CHECK(parseFails(nested).message == "more than 64 nested signs or parentheses");
  CHECK(parseFails(std::string(65, '-') + "1").message ==
        "more than 64 nested signs or parentheses");
  std::string ok = std::string(64, '(') + "1" + std::string(64, ')');
  CHECK(parseOk(ok).evaluateConstant() == 1);
  // A long flat sum evaluates iteratively.
  std::string sum = "1";
  for (int i = 0; i < 1000; ++i) sum += "+1";
  CHECK(parseOk(sum).evaluateConstant() == 1001);
}

TEST_CASE("numbers are strict decimals and format in shortest round-trip form",
          "[protocols][expression]") {
  CHECK(parseNumber("0.0833") == 0.0833);
  CHECK(parseNumber("-3") == -3.0);
  CHECK(parseNumber("+3") == 3.0);
  CHECK_FALSE(parseNumber("inf"));
  CHECK_FALSE(parseNumber("nan"));
  CHECK_FALSE(parseNumber("0x10"));
  CHECK_FALSE(parseNumber("1/6"));
  CHECK_FALSE(parseNumber("1e400"));
  CHECK_FALSE(parseNumber(" 1"));
  CHECK(formatNumber(0.1) == "0.1");
  CHECK(formatNumber(2.0) == "2");
  CHECK(formatNumber(-0.0) == "0");
  CHECK(formatNumber(1.0 / 3) == "0.3333333333333333");
  for (double v : {0.1, 1.0 / 3, 1e-300, 123456789.125, -2.5e17})
    CHECK(*parseNumber(formatNumber(v)) == v);
}
