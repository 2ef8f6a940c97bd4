// The compiled form of a protocol's stimulus blocks: the constant values (Protocol::stimuli.base)
// plus one binding per value that depends on the space, and the checks that relate several
// fields. load() builds it; validation and expand() run it once per point of the space.
#pragma once

#include "protocols/expression.hpp"
#include "protocols/protocol.hpp"

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace apparatus::protocols {

struct Problem {
  std::string code;
  std::string message;
  std::string hint;
};

// Where relative paths resolve and which folders they may reach.
struct PathContext {
  std::filesystem::path folder;     // the protocol's folder, absolute
  std::filesystem::path assetsDir;  // the project's assets/, absolute
  bool allowOutside = false;
  bool checkFiles = true;

  // `written` as the protocol spells it; a Problem when it escapes, is missing or is not a file.
  std::optional<Problem> resolve(const std::string& written, std::filesystem::path& resolved) const;
};

// "${name}" pieces of a text value; a piece with variable < 0 is literal text.
struct TextTemplate {
  struct Piece {
    std::string text;
    long variable = -1;  // index into SpaceSpec::variables
  };
  std::vector<Piece> pieces;
  bool isConstant() const;
  std::string canonical() const;  // the text as written, "${name}" for variables
};

namespace detail {

struct NumberBinding {
  std::string path;     // "stimuli.material.k_n"
  std::string pointer;  // JSON pointer into toJson(StimulusParams): "/material/k_n"
  core::FileLoc loc;
  Expression expr;      // bound to environment slots
  double lo = 0, hi = 0;
  bool loOpen = false, hiOpen = false;
  std::string rangeText;  // "(0, 1]"
  bool integer = false;
  std::function<void(StimulusParams&, double)> set;
};

struct TextBinding {
  std::string path;
  std::string pointer;
  core::FileLoc loc;
  TextTemplate text;
  // Checks a value (resolving it when it names a file); pure, so its result can be cached per
  // distinct text.
  std::function<std::optional<Problem>(const std::string&, std::filesystem::path& resolved)>
      prepare;
  // Stores a value that prepare() accepted.
  std::function<void(StimulusParams&, const std::string&, const std::filesystem::path&)> set;
};

struct CrossCheck {
  core::FileLoc loc;
  std::function<std::optional<Problem>(StimulusParams&)> check;
};

struct StimulusTemplate {
  // Environment: slot i < variables.size() holds variable i (its value, or its level index for
  // a text variable); then one slot per definition.
  std::vector<Expression> definitions;
  std::vector<NumberBinding> numbers;
  std::vector<TextBinding> texts;
  std::vector<CrossCheck> checks;
  PathContext paths;
};

}  // namespace detail

}  // namespace apparatus::protocols
