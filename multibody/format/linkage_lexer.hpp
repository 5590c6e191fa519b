// Tokens of the linkage text format (see docs/linkage-format.md): names,
// numbers, punctuation, ends of lines; '#' starts a comment.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace mechsynth::multibody {

struct SourceLocation {
  int line = 0, col = 0;  ///< 1-based
};

/// A bad linkage file: what() reads "file:line:col: message".
struct LinkageError : std::runtime_error {
  LinkageError(const std::string& in, SourceLocation at, const std::string& message)
      : std::runtime_error(in + ":" + std::to_string(at.line) + ":" + std::to_string(at.col) + ": " + message),
        file(in),
        where(at) {}
  std::string file;  ///< the file's name as given
  SourceLocation where;
};

struct Token {
  enum class Kind { Name, Number, Punct, EndOfLine, EndOfFile } kind;
  std::string text;     ///< the name or punctuation ("..", "(", "@", ...)
  double number = 0.0;  ///< Number
  SourceLocation at;
  size_t offset = 0;    ///< where the token starts in the text [bytes]
  bool is(const char* p) const { return kind == Kind::Punct && text == p; }
  bool isName(const char* n) const { return kind == Kind::Name && text == n; }
};

/// Splits the whole text into tokens; throws LinkageError on a stray character.
std::vector<Token> tokenize(std::string_view text, const std::string& file);

}  // namespace mechsynth::multibody
