#include "mechsynth/multibody/format/linkage_lexer.hpp"

#include <cctype>
#include <charconv>
#include <cmath>

namespace mechsynth::multibody {

std::vector<Token> tokenize(std::string_view s, const std::string& file) {
  std::vector<Token> out;
  int line = 1, col = 1;
  size_t i = 0;
  auto at = [&] { return SourceLocation{line, col}; };
  auto push = [&](Token::Kind kind, std::string text, double number) { out.push_back({kind, std::move(text), number, at(), i}); };
  auto advance = [&](size_t n) {
    i += n;
    col += static_cast<int>(n);
  };
  if (s.substr(0, 3) == "\xEF\xBB\xBF") i = 3;  // a UTF-8 byte-order mark, as some editors write
  // A line ends at \n, \r\n or a lone \r (old Mac files).
  auto lineEnd = [&](size_t k) { return s[k] == '\n' || (s[k] == '\r' && (k + 1 >= s.size() || s[k + 1] != '\n')); };
  while (i < s.size()) {
    const char c = s[i];
    if (lineEnd(i)) {
      // Consecutive ends of lines are one token: blank lines cost no memory.
      if (out.empty() || out.back().kind != Token::Kind::EndOfLine) push(Token::Kind::EndOfLine, "", 0.0);
      ++i;
      ++line;
      col = 1;
    } else if (c == '#') {
      while (i < s.size() && !lineEnd(i)) advance(1);
    } else if (c == ' ' || c == '\t' || c == '\r') {
      advance(1);
    } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      size_t j = i;
      while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '_')) ++j;
      push(Token::Kind::Name, std::string(s.substr(i, j - i)), 0.0);
      advance(j - i);
    } else if (std::isdigit(static_cast<unsigned char>(c)) ||
               (c == '.' && i + 1 < s.size() && std::isdigit(static_cast<unsigned char>(s[i + 1])))) {
      size_t j = i;
      while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
      if (j < s.size() && s[j] == '.' && !(j + 1 < s.size() && s[j + 1] == '.')) {  // "0..1" is a range
        ++j;
        while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
      }
      if (j < s.size() && (s[j] == 'e' || s[j] == 'E')) {
        size_t k = j + 1;
        if (k < s.size() && (s[k] == '+' || s[k] == '-')) ++k;
        if (k < s.size() && std::isdigit(static_cast<unsigned char>(s[k]))) {
          j = k;
          while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
        }
      }
      double v = 0.0;
      const auto r = std::from_chars(s.data() + i, s.data() + j, v);
      if (r.ec != std::errc() || !std::isfinite(v))
        throw LinkageError(file, at(), "number '" + std::string(s.substr(i, j - i)) + "' is out of range");
      push(Token::Kind::Number, std::string(s.substr(i, j - i)), v);
      advance(j - i);
    } else if (c == '.' && i + 1 < s.size() && s[i + 1] == '.') {
      push(Token::Kind::Punct, "..", 0.0);
      advance(2);
    } else if (std::string_view("()[],=+-*/.@").find(c) != std::string_view::npos) {
      push(Token::Kind::Punct, std::string(1, c), 0.0);
      advance(1);
    } else {
      const bool printable = std::isprint(static_cast<unsigned char>(c));
      throw LinkageError(file, at(),
                         printable ? std::string("unexpected character '") + c + "'"
                                   : "unexpected byte " + std::to_string(static_cast<unsigned char>(c)));
    }
  }
  push(Token::Kind::EndOfLine, "", 0.0);
  push(Token::Kind::EndOfFile, "", 0.0);
  return out;
}

}  // namespace mechsynth::multibody
