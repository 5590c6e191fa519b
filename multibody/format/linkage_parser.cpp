// Reads the linkage text format into a Model.
//
// One statement per line, in any order: units, param, point, body, revolute,
// prismatic, slot, drive, spring, torque, gravity, force, initial,
// simulate, output. Points are expressions of
// parameters and other points and are resolved on demand (a cycle is an
// error), so a point may be used before the line that defines it. Every
// error is a LinkageError at the token it concerns, with the nearest known
// name as a hint where one helps. The parser never recurses deeper than a
// fixed bound and never allocates more than a constant times the input.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/format/linkage_reader.hpp"

#include "mechsynth/multibody/builder/model_builder.hpp"
#include "mechsynth/common/bounded_read.hpp"

namespace mechsynth::multibody {

std::string nearestName(const std::string& name, const std::vector<std::string>& candidates) {
  auto distance = [](const std::string& a, const std::string& b) {
    std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
      cur[0] = i;
      for (size_t j = 1; j <= b.size(); ++j) {
        const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                          std::tolower(static_cast<unsigned char>(b[j - 1]));
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (same ? 0 : 1)});
      }
      std::swap(prev, cur);
    }
    return prev[b.size()];
  };
  // The distance costs |name| x |candidate|: a hint for a name of thousands
  // of characters would take minutes and help no one.
  constexpr size_t kLongest = 64;
  std::string best;
  if (name.size() > kLongest) return best;
  size_t bestd = std::max<size_t>(2, name.size() / 3) + 1;
  for (const auto& c : candidates) {
    if (c.size() > kLongest || c.size() + bestd <= name.size() || name.size() + bestd <= c.size()) continue;
    const size_t d = distance(name, c);
    if (d < bestd) bestd = d, best = c;
  }
  return best;
}

namespace linkage_detail {

Model Reader::read() {
  static const std::vector<std::string> keywords = [] {
    std::vector<std::string> k{"point"};
    for (const auto& s : statements()) k.emplace_back(s.keyword);
    return k;
  }();
  // Pass 1: keywords, names and their places, so that any order works.
  std::vector<std::pair<const Statement*, std::string>> byKind;
  for (const auto& s : statements_) {
    const Token& k = s.tokens.front();
    if (k.kind != Token::Kind::Name || std::find(keywords.begin(), keywords.end(), k.text) == keywords.end())
      fail(k.at, "unknown statement '" + k.text + "'" + hint(k.text, keywords));
    byKind.emplace_back(&s, k.text);
    if (k.text == "point" || k.text == "param" || k.text == "body") {
      if (s.tokens.size() < 2 || s.tokens[1].kind != Token::Kind::Name)
        fail(s.tokens.size() < 2 ? k.at : s.tokens[1].at, "expected a name after '" + k.text + "'");
      const Token& name = s.tokens[1];
      if (name.text == "ground" || name.text == "t" || name.text == "pi")
        fail(name.at, "'" + name.text + "' is a reserved name");
      claim(k.text == "param" ? "parameter" : k.text, name);
      if (k.text == "body") body_names_.push_back(name.text);
    }
  }
  auto each = [&](const char* kind, auto&& fn) {
    for (const auto& [s, k] : byKind)
      if (k == kind) {
        Cursor c(*s, file_);
        c.next();  // the keyword
        try {
          fn(c);
        } catch (const ModelError& e) {
          fail(s->at(), e.what());
        }
      }
  };
  // The statements in the table's order; points after the parameters: parse
  // all, then resolve in file order (dependencies on demand).
  for (const auto& statement : statements()) {
    each(statement.keyword, [&](Cursor& c) { (this->*statement.read)(c); });
    if (std::string_view(statement.keyword) == "param") readPoints(byKind);
  }
  if (bodies_.empty()) fail({1, 1}, "the file defines no body");
  try {
    return b_.build();
  } catch (const ModelError& e) {
    SourceLocation at{1, 1};
    if (auto it = defined_.find(e.subject); it != defined_.end()) at = it->second;
    fail(at, e.what());
  }
}

void Reader::readPoints(const std::vector<std::pair<const Statement*, std::string>>& byKind) {
  for (const auto& [s, k] : byKind)
    if (k == "point") {
      Cursor c(*s, file_);
      c.next();
      const Token& name = c.expectName("a point name");
      c.expectPunct("=");
      AstPtr ast = c.expression();
      c.expectEnd();
      points_[name.text] = PendingPoint{s, std::move(ast), 0, PointIndex()};
      point_order_.push_back(name.text);
    }
  resolvePointsInOrder();
}

}  // namespace linkage_detail


Model parseLinkage(std::string_view text, const std::string& file) {
  return linkage_detail::Reader(text, file).read();
}

Model loadLinkage(const std::string& path) {
  return parseLinkage(common::readFileBounded(path, common::kLinkageFileBudget, "linkage file"), path);
}

}  // namespace mechsynth::multibody
