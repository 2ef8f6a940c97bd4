#include "protocols/expression.hpp"

#include "core/error.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

namespace apparatus::protocols {

namespace {

bool isDigit(char c) { return c >= '0' && c <= '9'; }
bool isIdentStart(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool isIdentChar(char c) { return isIdentStart(c) || isDigit(c); }

// Length of the longest prefix of `text` that has the shape of a decimal number; 0 if none.
std::size_t numberPrefix(std::string_view text) {
  std::size_t i = 0, n = text.size();
  std::size_t digits = 0;
  while (i < n && isDigit(text[i])) ++i, ++digits;
  if (i < n && text[i] == '.') {
    ++i;
    while (i < n && isDigit(text[i])) ++i, ++digits;
  }
  if (digits == 0) return 0;
  if (i < n && (text[i] == 'e' || text[i] == 'E')) {
    std::size_t j = i + 1;
    if (j < n && (text[j] == '+' || text[j] == '-')) ++j;
    std::size_t expDigits = 0;
    while (j < n && isDigit(text[j])) ++j, ++expDigits;
    if (expDigits > 0) i = j;
  }
  return i;
}

// from_chars refuses a leading '+' and accepts "inf"/"nan"; the caller has checked the shape.
std::optional<double> convert(std::string_view digits) {
  double value = 0;
  auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec != std::errc() || ptr != digits.data() + digits.size() || !std::isfinite(value))
    return std::nullopt;
  return value;
}

}  // namespace

std::optional<double> parseNumber(std::string_view text) {
  bool negative = false;
  if (!text.empty() && (text[0] == '+' || text[0] == '-')) {
    negative = text[0] == '-';
    text.remove_prefix(1);
  }
  if (text.empty() || numberPrefix(text) != text.size()) return std::nullopt;
  auto value = convert(text);
  if (!value) return std::nullopt;
  return negative ? -*value : *value;
}

std::string formatNumber(double value) {
  if (value == 0) return "0";  // also -0
  return fmt::format("{}", value);
}

bool isIdentifier(std::string_view text) {
  if (text.empty() || !isIdentStart(text[0])) return false;
  for (char c : text)
    if (!isIdentChar(c)) return false;
  return true;
}

// Recursive descent with an explicit nesting budget; emits postfix code.
class ExpressionParser {
 public:
  ExpressionParser(std::string_view text, Expression& out) : m_text(text), m_out(out) {}

  bool run(Expression::ParseError* error) {
    skipSpace();
    if (m_pos >= m_text.size()) return fail("the expression is empty", error);
    if (!parseSum()) return report(error);
    skipSpace();
    if (m_pos < m_text.size()) {
      char c = m_text[m_pos];
      if (c == ')') m_message = "unbalanced ')'";
      else m_message = fmt::format("unexpected '{}' (an expression has numbers, names, + - * / "
                                   "and parentheses)", printable(c));
      m_errorPos = m_pos;
      return report(error);
    }
    return true;
  }

 private:
  static std::string printable(char c) {
    auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) return fmt::format("\\x{:02x}", u);
    return std::string(1, c);
  }
  bool fail(std::string message, Expression::ParseError* error) {
    m_message = std::move(message);
    m_errorPos = m_pos;
    return report(error);
  }
  bool report(Expression::ParseError* error) {
    if (error) *error = {m_message, m_errorPos};
    return false;
  }
  bool setError(std::string message) {
    if (m_message.empty()) {
      m_message = std::move(message);
      m_errorPos = m_pos;
    }
    return false;
  }
  void skipSpace() {
    while (m_pos < m_text.size() && (m_text[m_pos] == ' ' || m_text[m_pos] == '\t')) ++m_pos;
  }
  void emit(Expression::Op op, double number = 0, std::size_t index = 0) {
    m_out.m_program.push_back({op, number, index});
  }

  bool parseSum() {
    if (!parseProduct()) return false;
    for (;;) {
      skipSpace();
      if (m_pos >= m_text.size()) return true;
      char c = m_text[m_pos];
      if (c != '+' && c != '-') return true;
      ++m_pos;
      if (!parseProduct()) return false;
      emit(c == '+' ? Expression::Op::Add : Expression::Op::Sub);
    }
  }

  bool parseProduct() {
    if (!parseUnary()) return false;
    for (;;) {
      skipSpace();
      if (m_pos >= m_text.size()) return true;
      char c = m_text[m_pos];
      if (c != '*' && c != '/') return true;
      ++m_pos;
      if (!parseUnary()) return false;
      emit(c == '*' ? Expression::Op::Mul : Expression::Op::Div);
    }
  }

  bool parseUnary() {
    skipSpace();
    int negations = 0;
    while (m_pos < m_text.size() && m_text[m_pos] == '-') {
      if (++negations > Expression::kMaxNesting)
        return setError(fmt::format("more than {} nested signs or parentheses",
                                    Expression::kMaxNesting));
      ++m_pos;
      skipSpace();
    }
    if (!parsePrimary()) return false;
    for (int i = 0; i < negations; ++i) emit(Expression::Op::Neg);
    return true;
  }

  bool parsePrimary() {
    skipSpace();
    if (m_pos >= m_text.size()) return setError("the expression ends where a value is expected");
    char c = m_text[m_pos];
    if (c == '(') {
      if (++m_depth > Expression::kMaxNesting)
        return setError(fmt::format("more than {} nested signs or parentheses",
                                    Expression::kMaxNesting));
      std::size_t open = m_pos++;
      if (!parseSum()) return false;
      skipSpace();
      if (m_pos >= m_text.size() || m_text[m_pos] != ')') {
        m_message = "'(' is never closed";
        m_errorPos = open;
        return false;
      }
      ++m_pos;
      --m_depth;
      return true;
    }
    if (isDigit(c) || c == '.') {
      std::size_t len = numberPrefix(m_text.substr(m_pos));
      if (len == 0) return setError("'.' must be followed by digits");
      auto value = convert(m_text.substr(m_pos, len));
      if (!value) return setError("this number is too large");
      std::size_t end = m_pos + len;
      if (end < m_text.size() && isIdentChar(m_text[end]))
        return setError(fmt::format("a number cannot be followed directly by '{}'",
                                    printable(m_text[end])));
      m_pos = end;
      emit(Expression::Op::Number, *value);
      return true;
    }
    if (isIdentStart(c)) {
      std::size_t start = m_pos;
      while (m_pos < m_text.size() && isIdentChar(m_text[m_pos])) ++m_pos;
      std::string name(m_text.substr(start, m_pos - start));
      skipSpace();
      if (m_pos < m_text.size() && m_text[m_pos] == '(') {
        m_pos = start;
        return setError(fmt::format("'{}(...)': expressions have no functions", name));
      }
      std::size_t index = 0;
      while (index < m_out.m_names.size() && m_out.m_names[index] != name) ++index;
      if (index == m_out.m_names.size()) {
        m_out.m_names.push_back(name);
        m_out.m_nameOffsets.push_back(start);
      }
      emit(Expression::Op::Name, 0, index);
      return true;
    }
    if (c == ')') return setError("a value is missing before ')'");
    if (c == '+' || c == '*' || c == '/')
      return setError(fmt::format("a value is missing before '{}'", c));
    return setError(fmt::format("unexpected '{}' (an expression has numbers, names, + - * / and "
                                "parentheses)",
                                printable(c)));
  }

  std::string_view m_text;
  Expression& m_out;
  std::size_t m_pos = 0;
  int m_depth = 0;
  std::string m_message;
  std::size_t m_errorPos = 0;
};

std::optional<Expression> Expression::parse(std::string_view text, ParseError* error) {
  if (text.size() > kMaxLength) {
    if (error) *error = {fmt::format("the expression is longer than {} characters", kMaxLength), 0};
    return std::nullopt;
  }
  Expression expr;
  ExpressionParser parser(text, expr);
  if (!parser.run(error)) return std::nullopt;
  return expr;
}

bool Expression::isLiteral() const {
  if (m_program.empty() || m_program[0].op != Op::Number) return false;
  for (std::size_t i = 1; i < m_program.size(); ++i)
    if (m_program[i].op != Op::Neg) return false;
  return true;
}

void Expression::bind(std::span<const std::size_t> slots) {
  APPARATUS_CHECK_EQ(slots.size(), m_names.size());
  m_slots.assign(slots.begin(), slots.end());
}

double Expression::evaluate(std::span<const double> values) const {
  APPARATUS_CHECK_EQ(m_slots.size(), m_names.size());
  // The program is at most kMaxLength long; a fixed stack keeps evaluation allocation-free.
  double stackBuffer[64];
  std::vector<double> heap;
  double* stack = stackBuffer;
  if (m_program.size() > 64) {
    heap.resize(m_program.size());
    stack = heap.data();
  }
  std::size_t top = 0;
  // The parser emits only programs whose operators find their operands on the stack, which the
  // static analyser cannot see.
  // NOLINTBEGIN(clang-analyzer-core.uninitialized.Assign,clang-analyzer-core.UndefinedBinaryOperatorResult)
  for (const Instr& in : m_program) {
    switch (in.op) {
      case Op::Number: stack[top++] = in.number; break;
      case Op::Name: {
        std::size_t slot = m_slots[in.index];
        APPARATUS_CHECK_LT(slot, values.size());
        stack[top++] = values[slot];
        break;
      }
      case Op::Neg: stack[top - 1] = -stack[top - 1]; break;
      case Op::Add: --top; stack[top - 1] = stack[top - 1] + stack[top]; break;
      case Op::Sub: --top; stack[top - 1] = stack[top - 1] - stack[top]; break;
      case Op::Mul: --top; stack[top - 1] = stack[top - 1] * stack[top]; break;
      case Op::Div: --top; stack[top - 1] = stack[top - 1] / stack[top]; break;
    }
  }
  // NOLINTEND(clang-analyzer-core.uninitialized.Assign,clang-analyzer-core.UndefinedBinaryOperatorResult)
  APPARATUS_CHECK_EQ(top, std::size_t(1));
  return stack[0];
}

double Expression::evaluateConstant() const {
  APPARATUS_CHECK(m_names.empty());
  Expression copy = *this;
  copy.m_slots.clear();
  return copy.evaluate({});
}

std::string Expression::canonical() const {
  // Rebuild infix text from the postfix program, tracking each piece's precedence:
  // 1 = sum, 2 = product, 3 = unary, 4 = atom.
  struct Piece {
    std::string text;
    int precedence;
  };
  std::vector<Piece> stack;
  auto wrap = [](const Piece& p, bool need) { return need ? "(" + p.text + ")" : p.text; };
  for (const Instr& in : m_program) {
    switch (in.op) {
      case Op::Number: stack.push_back({formatNumber(in.number), 4}); break;
      case Op::Name: stack.push_back({m_names[in.index], 4}); break;
      case Op::Neg: {
        Piece operand = std::move(stack.back());
        stack.back() = {"-" + wrap(operand, operand.precedence < 3), 3};
        break;
      }
      default: {
        Piece right = std::move(stack.back());
        stack.pop_back();
        Piece left = std::move(stack.back());
        int prec = (in.op == Op::Add || in.op == Op::Sub) ? 1 : 2;
        const char* symbol = in.op == Op::Add ? " + " : in.op == Op::Sub ? " - "
                             : in.op == Op::Mul ? " * " : " / ";
        // Left-associative: a right operand of equal precedence keeps its parentheses so
        // the text re-parses to the same evaluation order.
        stack.back() = {wrap(left, left.precedence < prec) + symbol +
                            wrap(right, right.precedence <= prec),
                        prec};
        break;
      }
    }
  }
  APPARATUS_CHECK_EQ(stack.size(), std::size_t(1));
  return stack[0].text;
}

}  // namespace apparatus::protocols
