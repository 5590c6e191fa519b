// A fitted design written as the user wrote its model: only the numbers
// after `param NAME =` change, so the points keep their expressions (an
// `intersect` stays an intersect) and the comments stay where they were.
#include <charconv>

#include "mechsynth/multibody/format/linkage_format.hpp"

namespace mechsynth::multibody {

namespace {

// The shortest text that reads back as exactly x.
std::string shortest(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

}  // namespace

std::optional<std::string> rewriteParameterValues(std::string_view text, const std::string& file, const Model& model,
                                                  std::span<const double> p) {
  if (p.size() != static_cast<size_t>(model.np())) return std::nullopt;
  std::vector<Token> tokens;
  try {
    tokens = tokenize(text, file);
  } catch (const LinkageError&) {
    return std::nullopt;
  }
  std::string out;
  size_t copied = 0;
  for (size_t k = 0; k + 3 < tokens.size(); ++k) {
    const bool starts = k == 0 || tokens[k - 1].kind == Token::Kind::EndOfLine;
    if (!starts || !tokens[k].isName("param") || tokens[k + 1].kind != Token::Kind::Name || !tokens[k + 2].is("="))
      continue;
    size_t in = k + 3;  // the nominal value's tokens run up to `in`
    while (in < tokens.size() && !tokens[in].isName("in") && tokens[in].kind != Token::Kind::EndOfLine) ++in;
    const auto index = model.findParameter(tokens[k + 1].text);
    if (in == k + 3 || !tokens[in].isName("in") || !index) return std::nullopt;
    const size_t begin = tokens[k + 3].offset, end = tokens[in - 1].offset + tokens[in - 1].text.size();
    std::string value = shortest(p[index->u()]);
    if (value.size() < end - begin) value.resize(end - begin, ' ');  // the columns after it stay aligned
    out.append(text.substr(copied, begin - copied)).append(value);
    copied = end;
  }
  out.append(text.substr(copied));
  // It must read back as the model at p, or it is not the design.
  try {
    const Model back = parseLinkage(out, file);
    if (back.np() != model.np()) return std::nullopt;
    for (int k = 0; k < model.np(); ++k) {
      const auto j = back.findParameter(model.parameters()[static_cast<size_t>(k)].name);
      if (!j || back.parameters()[j->u()].nominal != p[static_cast<size_t>(k)]) return std::nullopt;
    }
  } catch (const LinkageError&) {
    return std::nullopt;
  }
  return out;
}

}  // namespace mechsynth::multibody
