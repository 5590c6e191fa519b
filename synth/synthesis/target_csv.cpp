#include "mechsynth/synth/synthesis/target_csv.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <sstream>
#include <utility>

#include "mechsynth/common/bounded_read.hpp"
#include "mechsynth/multibody/format/linkage_lexer.hpp"

namespace mechsynth::synth {

namespace {

constexpr size_t kMostColumns = 10000;

// The first `most` columns of one CSV line, with the column (1-based) where
// each starts (a line of millions of commas costs no more than `most` cells).
std::vector<std::pair<std::string, int>> splitCsv(const std::string& line, size_t most) {
  std::vector<std::pair<std::string, int>> cells;
  size_t start = 0;
  while (cells.size() < most) {
    const size_t comma = line.find(',', start);
    std::string cell = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const size_t a = cell.find_first_not_of(" \t\r"), b = cell.find_last_not_of(" \t\r");
    cells.emplace_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1), static_cast<int>(start) + 1);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

enum class Column { Time, X, Y, Other };

// A header cell's role: case aside, "t" or "time" the instant, "x" and "y" the point.
Column columnOf(std::string name) {
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (name == "t" || name == "time") return Column::Time;
  if (name == "x") return Column::X;
  if (name == "y") return Column::Y;
  return Column::Other;
}

std::string joined(const std::vector<std::pair<std::string, int>>& cells) {
  std::string out;
  for (const auto& c : cells) out += (out.empty() ? "'" : ", '") + c.first + "'";
  return out;
}

// The header's columns of t, x and y (t: -1 for a path), the others
// listed in tp.ignored and a P.x, P.y pair's point in tp.point; a header
// without x and y fails naming what it found.
std::array<int, 3> headerColumns(const std::vector<std::pair<std::string, int>>& head, const std::string& path,
                                 int lineNo, TargetPoints& tp) {
  auto fail = [&](int col, const std::string& msg) { throw multibody::LinkageError(path, {lineNo, col}, msg); };
  int ct = -1, cx = -1, cy = -1;
  for (size_t k = 0; k < head.size(); ++k) {
    const Column role = columnOf(head[k].first);
    int* slot = role == Column::Time ? &ct : role == Column::X ? &cx : role == Column::Y ? &cy : nullptr;
    if (!slot) {
      tp.ignored.push_back(head[k].first);
      continue;
    }
    if (*slot >= 0)
      fail(head[k].second,
           "a second column '" + head[k].first + "' (the first is '" + head[static_cast<size_t>(*slot)].first + "')");
    *slot = static_cast<int>(k);
  }
  if (cx < 0 && cy < 0) {
    // `simulate --csv` names a point's columns P.x, P.y, the output points first: the first such pair is the point
    for (size_t k = 0; k + 1 < head.size() && cx < 0; ++k) {
      const std::string& a = head[k].first;
      if (a.size() > 2 && a.compare(a.size() - 2, 2, ".x") == 0 && head[k + 1].first == a.substr(0, a.size() - 2) + ".y")
        cx = static_cast<int>(k), cy = static_cast<int>(k + 1), tp.point = a.substr(0, a.size() - 2);
    }
    if (cx >= 0) std::erase_if(tp.ignored, [&](const std::string& n) { return n == head[static_cast<size_t>(cx)].first ||
                                                                              n == head[static_cast<size_t>(cy)].first; });
  }
  if (cx < 0 || cy < 0)
    fail(1, "the header must name the columns x and y (or P.x, P.y as simulate --csv writes them; and t "
            "for a timed target); it names " + joined(head));
  return {ct, cx, cy};
}

}  // namespace

TargetPoints parseTarget(const std::string& text, const std::string& path, const multibody::TimeSpan* span) {
  const bool bom = text.rfind("\xEF\xBB\xBF", 0) == 0;  // a UTF-8 byte-order mark, as spreadsheets write
  std::istringstream in(bom ? text.substr(3) : text);
  auto fail = [&](int line, int col, const std::string& msg) -> TargetPoints {
    throw multibody::LinkageError(path, {line, col}, msg);
  };
  std::string line;
  int lineNo = 0;
  bool any = false;
  while (std::getline(in, line)) {
    ++lineNo;
    if ((any = line.find_first_not_of(" \t\r") != std::string::npos)) break;
  }
  if (!any) return fail(std::max(lineNo, 1), 1, "the target file is empty (expected a header t,x,y and rows)");
  const auto head = splitCsv(line, kMostColumns + 1);
  if (head.size() > kMostColumns) return fail(lineNo, 1, "the header has more than 10000 columns");
  TargetPoints tp;
  const auto [ct, cx, cy] = headerColumns(head, path, lineNo, tp);
  tp.timed = ct >= 0;
  std::vector<int> rows;  // each point's line
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto cells = splitCsv(line, static_cast<size_t>(std::max({ct, cx, cy})) + 1);
    double v[3] = {0.0, 0.0, 0.0};
    const int cols[3] = {ct, cx, cy};
    for (int j = tp.timed ? 0 : 1; j < 3; ++j) {
      const auto c = static_cast<size_t>(cols[j]);
      if (c >= cells.size()) return fail(lineNo, static_cast<int>(line.size()) + 1, "missing column " + head[c].first);
      size_t used = 0;
      try {
        v[j] = std::stod(cells[c].first, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != cells[c].first.size() || !std::isfinite(v[j]))
        return fail(lineNo, cells[c].second, "'" + cells[c].first + "' is not a number");
    }
    if (!tp.timed) {
      // a path: in order, and no point twice in a row (it would fix no instant)
      if (!tp.x.empty() && v[1] == tp.x.back() && v[2] == tp.y.back())
        return fail(lineNo, cells[static_cast<size_t>(cx)].second,
                    "this point repeats the one on line " + std::to_string(rows.back()));
      tp.x.push_back(v[1]), tp.y.push_back(v[2]);
      rows.push_back(lineNo);
      continue;
    }
    if (!tp.t.empty() && !(v[0] > tp.t.back()))
      return fail(lineNo, cells[static_cast<size_t>(ct)].second, "times must increase strictly");
    if (span && (v[0] < span->t0 - 1e-12 || v[0] > span->t1 + 1e-12)) {
      std::ostringstream msg;
      msg << "time " << v[0] << " s lies outside the model's span [" << span->t0 << ", " << span->t1 << "] s";
      return fail(lineNo, cells[static_cast<size_t>(ct)].second, msg.str());
    }
    tp.t.push_back(v[0]), tp.x.push_back(v[1]), tp.y.push_back(v[2]);
  }
  if (tp.x.empty()) return fail(lineNo, 1, "no target points");
  // A path without timing: each point's instant is found with the design.
  // Three points are the fewest that make a path (two fix no shape).
  if (!tp.timed && tp.x.size() < kFewestPathPoints)
    return fail(lineNo, 1, "a target without times needs at least " + std::to_string(kFewestPathPoints) +
                               " points (it has " + std::to_string(tp.x.size()) + ")");
  return tp;
}

TargetPoints readTarget(const std::string& path, const multibody::TimeSpan* span) {
  return parseTarget(common::readFileBounded(path, common::kTargetFileBudget, "target file"), path, span);
}

}  // namespace mechsynth::synth
