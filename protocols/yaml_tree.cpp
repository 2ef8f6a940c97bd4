#include "protocols/yaml_tree.hpp"

#include <fmt/format.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/exceptions.h>
#include <yaml-cpp/mark.h>
#include <yaml-cpp/parser.h>

#include <map>
#include <sstream>
#include <unordered_map>

namespace apparatus::protocols {

std::size_t YamlNode::indexOf(std::string_view key) const {
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (keys[i].text == key) return i;
  return std::string_view::npos;
}

const YamlNode* YamlNode::find(std::string_view key) const {
  std::size_t i = indexOf(key);
  return i == std::string_view::npos ? nullptr : &items[i];
}

std::string YamlNode::describe() const {
  switch (kind) {
    case Kind::Null: return "nothing";
    case Kind::Map: return keys.empty() ? "an empty map" : "a map";
    case Kind::Sequence:
      return items.empty()
                 ? "an empty list"
                 : fmt::format("a list of {} value{}", items.size(), items.size() == 1 ? "" : "s");
    case Kind::Scalar: {
      std::string shown = value.size() > 40 ? value.substr(0, 37) + "..." : value;
      for (char& c : shown)
        if (c == '\n' || c == '\r') c = ' ';
      return fmt::format("'{}'", shown);
    }
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Gate 1 and 2: bytes and nesting, on the raw text.

namespace {

// Length of the valid UTF-8 sequence at text[i], or 0.
std::size_t utf8Length(std::string_view text, std::size_t i) {
  auto b = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  unsigned char c = b(i);
  std::size_t len = c < 0x80           ? 1
                    : (c >> 5) == 0x6  ? 2
                    : (c >> 4) == 0xe  ? 3
                    : (c >> 3) == 0x1e ? 4
                                       : 0;
  if (len == 0 || i + len > text.size()) return 0;
  for (std::size_t k = 1; k < len; ++k)
    if ((b(i + k) & 0xc0) != 0x80) return 0;
  if (len == 2 && c < 0xc2) return 0;                           // overlong
  if (len == 3) {
    unsigned cp = ((c & 0x0f) << 12) | ((b(i + 1) & 0x3f) << 6) | (b(i + 2) & 0x3f);
    if (cp < 0x800 || (cp >= 0xd800 && cp <= 0xdfff)) return 0;  // overlong, surrogate
  }
  if (len == 4) {
    unsigned cp = ((c & 0x07) << 18) | ((b(i + 1) & 0x3f) << 12) | ((b(i + 2) & 0x3f) << 6) |
                  (b(i + 3) & 0x3f);
    if (cp < 0x10000 || cp > 0x10ffff) return 0;
  }
  return len;
}

PrescanResult failAt(std::string code, std::string message, std::string hint, int line, int col) {
  PrescanResult r;
  r.ok = false;
  r.code = std::move(code);
  r.message = std::move(message);
  r.hint = std::move(hint);
  r.line = line;
  r.column = col;
  return r;
}

bool isBlank(char c) { return c == ' ' || c == '\t'; }

// Nesting estimate. It follows YAML's structure closely enough that every level yaml-cpp
// would recurse into is counted (quotes, comments and block scalars are skipped only where
// YAML itself treats them as such), so a file that passes cannot drive yaml-cpp deep.
class NestingScan {
 public:
  explicit NestingScan(int maxDepth) : m_maxDepth(maxDepth) {}

  // Returns false (with m_line/m_col) once the limit is exceeded.
  bool line(std::string_view text, int lineNo) {
    std::size_t n = text.size();
    std::size_t indent = 0;
    while (indent < n && text[indent] == ' ') ++indent;
    bool blankLine = true;
    for (std::size_t k = indent; k < n; ++k)
      if (!isBlank(text[k])) {
        blankLine = false;
        break;
      }

    if (m_blockScalar) {
      if (blankLine) return true;
      if (m_contentIndent < 0) {
        if (int(indent) > m_parentIndent) {
          m_contentIndent = int(indent);
          return true;
        }
      } else if (int(indent) >= m_contentIndent) {
        return true;
      }
      m_blockScalar = false;
    }

    std::size_t pos = 0;
    bool tokenStart = true;
    std::size_t tokenCol = 0;
    if (m_quote == 0 && m_flow == 0) {
      if (blankLine || text[indent] == '#') return true;
      if (text[indent] == '\t') {
        // A tab before the first character of a structure line would be read as indentation
        // (inside block scalars, quotes and brackets tabs are ordinary white space).
        std::size_t j = indent;
        while (j < n && isBlank(text[j])) ++j;
        if (j < n && text[j] != '#') {
          m_tabLine = lineNo;
          m_failLine = lineNo;
          m_failCol = int(indent) + 1;
          return false;
        }
        return true;
      }
      while (!m_stack.empty() && m_stack.back() >= int(indent)) m_stack.pop_back();
      m_stack.push_back(int(indent));
      pos = indent;
      tokenCol = indent;
      if (!check(lineNo, pos)) return false;
    } else if (m_quote == 0) {
      tokenStart = true;  // a new line inside a flow collection starts a token
    }

    for (; pos < n; ++pos) {
      char c = text[pos];
      if (m_quote != 0) {
        if (m_quote == '\'' && c == '\'') {
          if (pos + 1 < n && text[pos + 1] == '\'') ++pos;
          else m_quote = 0;
        } else if (m_quote == '"' && c == '\\') {
          ++pos;
        } else if (m_quote == '"' && c == '"') {
          m_quote = 0;
        }
        continue;
      }
      if (c == '#' && (pos == 0 || isBlank(text[pos - 1]))) break;
      bool nextBlank = pos + 1 >= n || isBlank(text[pos + 1]);
      if (tokenStart) {
        if (isBlank(c)) continue;
        if (c == '\'' || c == '"') {
          m_quote = c;
          tokenStart = false;
          tokenCol = pos;
          continue;
        }
        if ((c == '|' || c == '>') && m_flow == 0 && blockScalarHeader(text.substr(pos + 1))) {
          m_blockScalar = true;
          m_contentIndent = -1;
          m_parentIndent = m_stack.empty() ? -1 : m_stack.back();
          return true;
        }
        if ((c == '-' || c == '?') && nextBlank && m_flow == 0) {
          push(int(pos));
          if (!check(lineNo, pos)) return false;
          continue;
        }
        if (c == '&' || c == '!' || c == '*') {  // anchor, tag or alias: skip the word
          while (pos + 1 < n && !isBlank(text[pos + 1]) &&
                 !(m_flow > 0 && (text[pos + 1] == ',' || text[pos + 1] == ']' ||
                                  text[pos + 1] == '}')))
            ++pos;
          continue;
        }
      }
      if (c == '[' || c == '{') {
        if (tokenStart || m_flow > 0) {
          ++m_flow;
          tokenStart = true;
          if (!check(lineNo, pos)) return false;
          continue;
        }
      } else if (m_flow > 0 && (c == ']' || c == '}')) {
        --m_flow;
        tokenStart = false;
        continue;
      } else if (m_flow > 0 && c == ',') {
        tokenStart = true;
        continue;
      } else if (c == ':' && nextBlank) {
        if (m_flow == 0) {
          push(int(tokenCol));
          if (!check(lineNo, pos)) return false;
        }
        tokenStart = true;
        continue;
      }
      if (tokenStart && !isBlank(c)) {
        tokenStart = false;
        tokenCol = pos;
      }
    }
    return true;
  }

  int maxSeen() const { return m_max; }
  bool tabFailure() const { return m_tabLine != 0; }
  int failedLine() const { return m_failLine; }
  int failedColumn() const { return m_failCol; }

 private:
  // `|` or `>` followed by an optional chomping indicator, then blanks or a comment. An
  // explicit indentation digit is not treated as a block scalar here (its lines are then
  // scanned as structure, which can only over-count).
  static bool blockScalarHeader(std::string_view rest) {
    std::size_t i = 0;
    if (i < rest.size() && (rest[i] == '+' || rest[i] == '-')) ++i;
    while (i < rest.size() && isBlank(rest[i])) ++i;
    return i == rest.size() || (rest[i] == '#' && i > 0 && isBlank(rest[i - 1]));
  }
  void push(int col) {
    if (m_stack.empty() || col > m_stack.back()) m_stack.push_back(col);
  }
  bool check(int lineNo, std::size_t pos) {
    int depth = int(m_stack.size()) + m_flow;
    if (depth > m_max) m_max = depth;
    if (depth > m_maxDepth) {
      m_failLine = lineNo;
      m_failCol = int(pos) + 1;
      return false;
    }
    return true;
  }

  int m_maxDepth;
  std::vector<int> m_stack;
  int m_flow = 0;
  char m_quote = 0;
  bool m_blockScalar = false;
  int m_contentIndent = -1;
  int m_parentIndent = -1;
  int m_max = 0;
  int m_failLine = 0, m_failCol = 0;
  int m_tabLine = 0;
};

}  // namespace

PrescanResult prescanYaml(std::string_view text, int maxDepth) {
  // A NUL anywhere means a binary file: say so rather than pointing at the first odd byte.
  if (std::size_t nul = text.find('\0'); nul != std::string_view::npos) {
    int nulLine = 1, nulCol = 1;
    for (std::size_t i = 0; i < nul; ++i) {
      if (text[i] == '\n') ++nulLine, nulCol = 1;
      else ++nulCol;
    }
    return failAt("protocol.binary", "the file contains a NUL byte: it is not a text file",
                  "a protocol is a UTF-8 text file written in YAML; check that you passed the "
                  "right file",
                  nulLine, nulCol);
  }

  // Bytes: UTF-8 text without control characters.
  int line = 1, col = 1;
  std::size_t start = 0;
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") start = 3;  // byte-order mark
  for (std::size_t i = start; i < text.size();) {
    unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++line;
      col = 1;
      ++i;
      continue;
    }
    if (c < 0x20 && c != '\t' && c != '\r') {
      return failAt("protocol.binary",
                    c == 0 ? "the file contains a NUL byte: it is not a text file"
                           : fmt::format("the file contains the control character 0x{:02x}: it "
                                         "is not a protocol text file", c),
                    "a protocol is a UTF-8 text file written in YAML; check that you passed the "
                    "right file",
                    line, col);
    }
    if (c == 0x7f)
      return failAt("protocol.binary", "the file contains the control character 0x7f",
                    "a protocol is a UTF-8 text file written in YAML; check that you passed the "
                    "right file",
                    line, col);
    std::size_t len = utf8Length(text, i);
    if (len == 0)
      return failAt("protocol.encoding",
                    fmt::format("invalid UTF-8 (byte 0x{:02x})", c),
                    "save the file as UTF-8 text", line, col);
    i += len;
    ++col;
  }

  // Nesting.
  NestingScan scan(maxDepth);
  std::size_t pos = start;
  int lineNo = 1;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view l = text.substr(pos, end - pos);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    if (!scan.line(l, lineNo)) {
      if (scan.tabFailure())
        return failAt("protocol.tab-indent", "a tab is used for indentation",
                      "YAML indents with spaces only; replace the tab with spaces",
                      scan.failedLine(), scan.failedColumn());
      PrescanResult r =
          failAt("protocol.too-deep",
                 fmt::format("the file nests lists and maps more than {} levels deep", maxDepth),
                 "a protocol needs only a few levels; look for runaway brackets or indentation",
                 scan.failedLine(), scan.failedColumn());
      r.estimatedDepth = scan.maxSeen();
      return r;
    }
    if (end == text.size()) break;
    pos = end + 1;
    ++lineNo;
  }
  PrescanResult ok;
  ok.estimatedDepth = scan.maxSeen();
  return ok;
}

// ---------------------------------------------------------------------------------------------
// Gate 3: yaml-cpp events into YamlNode.

namespace {

struct Abort {};

class TreeBuilder : public YAML::EventHandler {
 public:
  TreeBuilder(const std::string& file, Diagnostics& diagnostics)
      : m_file(file), m_diagnostics(diagnostics) {}

  std::optional<YamlNode> take() { return std::move(m_root); }

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}

  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    YamlNode node;
    node.kind = YamlNode::Kind::Null;
    setMark(node, mark);
    add(std::move(node), anchor, 1);
  }

  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    auto it = m_anchors.find(anchor);
    if (it == m_anchors.end()) {
      fatal("protocol.alias", mark, "this alias refers to a list or map that contains it",
            "an alias (*name) can only repeat a value that is complete where the alias appears");
    }
    std::size_t cost = it->second.nodes;
    // The copy keeps the alias's own position so errors about it point here.
    YamlNode copy = it->second.node;
    setMark(copy, mark);
    add(std::move(copy), 0, cost);
  }

  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                const std::string& value) override {
    YamlNode node;
    node.kind = YamlNode::Kind::Scalar;
    node.value = value;
    node.plain = tag == "?";
    setMark(node, mark);
    add(std::move(node), anchor, 1);
  }

  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(YamlNode::Kind::Sequence, mark, anchor);
  }
  void OnSequenceEnd() override { close(); }

  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(YamlNode::Kind::Map, mark, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Frame {
    YamlNode node;
    YAML::anchor_t anchor = 0;
    std::size_t nodesAtOpen = 0;
    bool expectKey = true;
    YamlNode::Key pendingKey;
    bool skipValue = false;  // the value of a duplicate or invalid key is dropped
    std::unordered_map<std::string, std::size_t> seen;  // key -> index (maps)
  };
  struct Anchored {
    YamlNode node;
    std::size_t nodes = 0;
  };

  void setMark(YamlNode& node, const YAML::Mark& mark) {
    node.line = mark.line + 1;
    node.column = mark.column + 1;
  }
  core::FileLoc loc(const YAML::Mark& mark) const {
    return {m_file, mark.line + 1, mark.column + 1};
  }

  [[noreturn]] void fatal(const std::string& code, const YAML::Mark& mark, std::string message,
                          std::string hint) {
    m_diagnostics.error(code, std::move(message), loc(mark), std::move(hint));
    throw Abort{};
  }

  void count(std::size_t n, int line, int column) {
    m_nodes += n;
    if (m_nodes > kMaxYamlNodes) {
      m_diagnostics.error("protocol.too-large",
                          fmt::format("the file holds more than {} values", kMaxYamlNodes),
                          {m_file, line, column},
                          "a protocol needs far fewer values; use a range ({from, to, steps}) "
                          "instead of a long list");
      throw Abort{};
    }
  }

  void open(YamlNode::Kind kind, const YAML::Mark& mark, YAML::anchor_t anchor) {
    if (int(m_stack.size()) >= kMaxNestingDepth) {
      fatal("protocol.too-deep", mark,
            fmt::format("the file nests lists and maps more than {} levels deep", kMaxNestingDepth),
            "a protocol needs only a few levels; look for runaway brackets or indentation");
    }
    count(1, mark.line + 1, mark.column + 1);
    Frame frame;
    frame.node.kind = kind;
    setMark(frame.node, mark);
    frame.anchor = anchor;
    frame.nodesAtOpen = m_nodes;
    m_stack.push_back(std::move(frame));
  }

  void close() {
    APPARATUS_CHECK(!m_stack.empty());
    Frame frame = std::move(m_stack.back());
    m_stack.pop_back();
    std::size_t nodes = m_nodes - frame.nodesAtOpen + 1;
    m_nodes -= nodes;  // add() counts them again
    add(std::move(frame.node), frame.anchor, nodes);
  }

  void add(YamlNode node, YAML::anchor_t anchor, std::size_t nodes) {
    count(nodes, node.line, node.column);
    if (anchor != 0) {
      count(nodes, node.line, node.column);  // the kept copy costs as much again
      m_anchors[anchor] = {node, nodes};
    }
    if (m_stack.empty()) {
      m_root = std::move(node);
      return;
    }
    Frame& top = m_stack.back();
    if (top.node.kind == YamlNode::Kind::Sequence) {
      top.node.items.push_back(std::move(node));
      return;
    }
    if (top.expectKey) {
      top.expectKey = false;
      top.skipValue = false;
      if (node.kind != YamlNode::Kind::Scalar) {
        m_diagnostics.error("protocol.key-type",
                            fmt::format("a key must be a name, not {}", node.describe()),
                            {m_file, node.line, node.column},
                            "write keys as plain names, e.g. `alpha_w: 0.2`");
        top.skipValue = true;
        return;
      }
      auto [it, inserted] = top.seen.emplace(node.value, top.node.keys.size());
      if (!inserted) {
        const YamlNode::Key& first = top.node.keys[it->second];
        m_diagnostics.error("protocol.duplicate-key",
                            fmt::format("duplicate key '{}'", node.value),
                            {m_file, node.line, node.column},
                            fmt::format("'{}' is already set at line {}, column {}; keep one of "
                                        "them",
                                        node.value, first.line, first.column));
        top.skipValue = true;
        return;
      }
      top.pendingKey = {node.value, node.line, node.column};
      return;
    }
    top.expectKey = true;
    if (top.skipValue) return;
    top.node.keys.push_back(std::move(top.pendingKey));
    top.node.items.push_back(std::move(node));
  }

  std::string m_file;
  Diagnostics& m_diagnostics;
  std::vector<Frame> m_stack;
  std::map<YAML::anchor_t, Anchored> m_anchors;
  std::optional<YamlNode> m_root;
  std::size_t m_nodes = 0;
};

}  // namespace

std::optional<YamlNode> parseYaml(std::string_view text, const std::string& fileName,
                                  Diagnostics& diagnostics) {
  if (text.size() > kMaxFileBytes) {
    diagnostics.error("protocol.too-large",
                      fmt::format("the file is {} bytes; a protocol may have at most {} bytes",
                                  text.size(), kMaxFileBytes),
                      {fileName, 0, 0},
                      "a protocol needs far less; use ranges instead of long lists");
    return std::nullopt;
  }
  PrescanResult scan = prescanYaml(text, kMaxNestingDepth);
  if (!scan.ok) {
    diagnostics.error(scan.code, scan.message, {fileName, scan.line, scan.column}, scan.hint);
    return std::nullopt;
  }

  std::istringstream in{std::string(text)};
  TreeBuilder builder(fileName, diagnostics);
  try {
    YAML::Parser parser(in);
    if (!parser.HandleNextDocument(builder)) {
      diagnostics.error("protocol.empty", "the file is empty", {fileName, 0, 0},
                        "start from one of the shipped protocols in protocols/, e.g. "
                        "protocols/hazy-gloss-rating.yaml");
      return std::nullopt;
    }
    // A second document would be ignored silently; refuse it.
    struct Counter : YAML::EventHandler {
      int line = 0, column = 0;
      bool any = false;
      void OnDocumentStart(const YAML::Mark& m) override {
        if (!any) line = m.line + 1, column = m.column + 1;
        any = true;
      }
      void OnDocumentEnd() override {}
      void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
      void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
      void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                    const std::string&) override {}
      void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                           YAML::EmitterStyle::value) override {}
      void OnSequenceEnd() override {}
      void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                      YAML::EmitterStyle::value) override {}
      void OnMapEnd() override {}
    } counter;
    if (parser.HandleNextDocument(counter)) {
      diagnostics.error("protocol.documents", "the file holds more than one YAML document",
                        {fileName, counter.line, counter.column},
                        "a protocol is one document: remove the '---' line and what follows, "
                        "or put each protocol in its own file");
      return std::nullopt;
    }
  } catch (const Abort&) {
    return std::nullopt;
  } catch (const YAML::Exception& e) {
    int line = e.mark.is_null() ? 0 : e.mark.line + 1;
    int column = e.mark.is_null() ? 0 : e.mark.column + 1;
    diagnostics.error("protocol.syntax", fmt::format("YAML syntax: {}", e.msg),
                      {fileName, line, column},
                      "check the indentation, colons and quotes on this line and the ones "
                      "just before it");
    return std::nullopt;
  }
  std::optional<YamlNode> root = builder.take();
  if (!root || root->isNull()) {
    diagnostics.error("protocol.empty", "the file holds no settings", {fileName, 0, 0},
                      "start from one of the shipped protocols in protocols/, e.g. "
                      "protocols/hazy-gloss-rating.yaml");
    return std::nullopt;
  }
  return root;
}

}  // namespace apparatus::protocols
