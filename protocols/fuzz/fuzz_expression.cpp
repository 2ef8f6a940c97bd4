// libFuzzer target: any bytes as an arithmetic expression. Parsing must never crash; every
// parsed expression must re-parse from its canonical text (within the parser's limits) to the
// same canonical text and the same value.
#include "protocols/expression.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using apparatus::protocols::Expression;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  Expression::ParseError error;
  auto e = Expression::parse(text, &error);
  if (!e) {
    if (error.offset > text.size()) std::abort();
    return 0;
  }
  std::vector<std::size_t> slots(e->names().size());
  std::vector<double> values(e->names().size());
  for (std::size_t i = 0; i < slots.size(); ++i) {
    slots[i] = i;
    values[i] = 0.5 + double(i);
  }
  e->bind(slots);
  double value = e->evaluate(values);
  std::string canonical = e->canonical();
  auto again = Expression::parse(canonical, &error);
  // The canonical spelling adds spaces and may merge signs, so it can pass a size limit the
  // original stayed within; that is not a finding.
  bool limit = error.message.find("longer than") != std::string::npos ||
               error.message.find("nested signs") != std::string::npos;
  if (!again && limit) return 0;
  if (!again) {
    std::fprintf(stderr, "canonical text does not parse: %s (%s)\n", canonical.c_str(),
                 error.message.c_str());
    std::abort();
  }
  if (again->canonical() != canonical || again->names() != e->names()) std::abort();
  again->bind(slots);
  double value2 = again->evaluate(values);
  if (!(value == value2 || (std::isnan(value) && std::isnan(value2)))) {
    std::fprintf(stderr, "value changed through canonical text: %s\n", canonical.c_str());
    std::abort();
  }
  return 0;
}
