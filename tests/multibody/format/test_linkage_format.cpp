// The linkage text format: the reference file against the C++-built model,
// write -> read round trips, any order, and malformed files that each give a
// file:line:col message naming the problem.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <random>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "malformed_linkages.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;
using mechsynth::testing::kFourBar;
using mechsynth::testing::replace;

namespace {

std::string errorOf(const std::string& text) {
  try {
    parseLinkage(text, "f.linkage");
  } catch (const LinkageError& e) {
    return e.what();
  }
  return "(no error)";
}


}  // namespace

TEST_CASE("write then read gives the same model") {
  const Model m = parseLinkage(kFourBar);
  const std::string text = writeLinkage(m);
  const Model back = parseLinkage(text, "written");
  CHECK(back.parameterNames() == m.parameterNames());
  CHECK(back.bodies().size() == m.bodies().size());
  CHECK(back.joints().size() == m.joints().size());
  CHECK(writeLinkage(back) == text);  // a fixed point
  Simulator a(m), b(back);
  const auto ra = a.run(m.nominal()), rb = b.run(back.nominal());
  REQUIRE(ra.summary.ok());
  CHECK((ra.points - rb.points).cwiseAbs().maxCoeff() < 1e-12);
  // with other parameter values written as the nominal ones
  const std::vector<double> p{60.0};
  const Model moved = parseLinkage(writeLinkage(m, p));
  CHECK(moved.nominal()[0] == 60.0);
}

TEST_CASE("statements may come in any order, points may use points defined later") {
  const std::string shuffled = R"(output B
drive crank angle = 30 * t
revolute O2 rocker ground
body rocker O2 B
point B = A + (240, 0)      # B defined from A, which comes later
body crank O1 A
revolute O1 ground crank
point A = (xA, 120)
body coupler A B
revolute A crank coupler
revolute B coupler rocker
point O1 = (0, 0)
point O2 = (200, 40)
param xA = 40 in [0, 140]
)";
  const Model m = parseLinkage(shuffled);
  Simulator s(m);
  const auto r = s.run(m.nominal());
  REQUIRE(r.summary.ok());
  CHECK(r.points(0, 0) == doctest::Approx(280.0));
}

TEST_CASE("drive laws are expressions of t with exact derivatives, degrees are converted") {
  const Model m = parseLinkage(replace(kFourBar, "drive crank angle = 30 * t", "drive crank angle = 20 * sin(90 * t)"));
  const MotionLaw& law = m.drivers()[0].law;
  const double d2r = M_PI / 180, t = 0.3;
  CHECK(law.derivative(0, t) == doctest::Approx(20 * d2r * std::sin(90 * d2r * t)).epsilon(1e-14));
  CHECK(law.derivative(1, t) == doctest::Approx(20 * d2r * 90 * d2r * std::cos(90 * d2r * t)).epsilon(1e-14));
  CHECK(law.derivative(2, t) == doctest::Approx(-20 * d2r * std::pow(90 * d2r, 2) * std::sin(90 * d2r * t)).epsilon(1e-14));
}

TEST_CASE("intersect() builds a point from two distances") {
  const Model m = parseLinkage(replace(kFourBar, "point B = (280, 120)", "point B = intersect(A, 240, O2, 113.13708498984761, 1)"));
  const std::vector<double> p = m.nominal();
  const PointExpr& B = m.points()[3].p0;
  CHECK(B.x.eval<double>(std::span<const double>(p)) == doctest::Approx(280.0).epsilon(1e-12));
  CHECK(B.y.eval<double>(std::span<const double>(p)) == doctest::Approx(120.0).epsilon(1e-12));
}

TEST_CASE("malformed files: file:line:col and the problem, never a crash") {
  const auto cases = testing::malformedLinkages();
  CHECK(cases.size() >= 30);
  for (const auto& c : cases) {
    const std::string e = errorOf(c.text);
    CHECK_MESSAGE(e.rfind(c.where, 0) == 0, "expected at " << c.where << ", got: " << e);
    CHECK_MESSAGE(e.find(c.what) != std::string::npos, "expected '" << c.what << "', got: " << e);
  }
}

TEST_CASE("a missing file is a clear error") {
  CHECK_THROWS_WITH_AS(loadLinkage("/nonexistent/x.linkage"),
                       "/nonexistent/x.linkage: cannot read the linkage file (No such file or directory)",
                       std::invalid_argument);
}

TEST_CASE("every example: write -> read is a fixed point and simulates the same") {
  int examples = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(MECHSYNTH_SOURCE_DIR) + "/examples")) {
    if (entry.path().extension() != ".linkage") continue;
    ++examples;
    const std::string name = entry.path().stem().string();
    const Model m = loadLinkage(entry.path().string());
    const std::string text = writeLinkage(m);
    CHECK_MESSAGE(text.size() < 20000, name << " writes " << text.size() << " bytes");
    const Model back = parseLinkage(text, name);
    CHECK(writeLinkage(back) == text);
    SimulatorOptions o;
    o.times = {0.0, 0.1, 0.2};
    Simulator a(m, o), b(back, o);
    const auto ra = a.run(m.nominal()), rb = b.run(back.nominal());
    REQUIRE_MESSAGE(ra.summary.ok(), name);
    REQUIRE(rb.summary.ok());
    CHECK_MESSAGE((ra.q - rb.q).cwiseAbs().maxCoeff() < 1e-9, name);
  }
  CHECK(examples >= 15);
}

TEST_CASE("every example: a design written as the user wrote it, only the parameters' values changed") {
  int rewritten = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(MECHSYNTH_SOURCE_DIR) + "/examples")) {
    if (entry.path().extension() != ".linkage") continue;
    const std::string name = entry.path().stem().string();
    std::ifstream in(entry.path(), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const Model m = parseLinkage(text, name);
    if (m.np() == 0) continue;
    std::vector<double> p;  // every value moved, to a number without a short decimal
    for (const auto& q : m.parameters()) p.push_back(q.lower + (q.upper - q.lower) * (q.nominal > q.lower ? 0.371 : 0.629));
    const auto out = rewriteParameterValues(text, name, m, p);
    REQUIRE_MESSAGE(out, name);
    // the same model as the one written whole at p, and the same text on every line but the params'
    const Model back = parseLinkage(*out, name);
    CHECK_MESSAGE(writeLinkage(back) == writeLinkage(m, p), name);
    std::istringstream a(text), b(*out);
    int changed = 0;
    for (std::string la, lb; std::getline(a, la) && std::getline(b, lb);) {
      if (la == lb) continue;
      CHECK_MESSAGE(la.find("param") != std::string::npos, name << ": " << la << " became " << lb);
      ++changed;
    }
    CHECK_MESSAGE(changed <= m.np(), name);
    ++rewritten;
  }
  CHECK(rewritten >= 10);
  // a value the range refuses is not written (the caller writes the model whole)
  const Model m = parseLinkage(kFourBar, "four-bar");
  std::vector<double> p = m.nominal();
  p[0] = m.parameters()[0].upper + 1.0;
  CHECK_FALSE(rewriteParameterValues(kFourBar, "four-bar", m, p));
}

TEST_CASE("deep input: long chains of points in reverse order, huge sums and deep expression trees never overflow the stack") {
  // 20,000 points each defined by the one on the next line (resolved in an
  // iterative depth-first order): the chain had overflowed at about 5,000.
  std::string chain = "units length mm  angle deg  time s\n";
  const int n = 20000;
  for (int k = n; k > 0; --k) chain += "point Q" + std::to_string(k) + " = Q" + std::to_string(k - 1) + " + (0, 0)\n";
  chain += "point Q0 = (10, 0)\npoint O = (0, 0)\nbody crank O Q" + std::to_string(n) +
           "\nrevolute O ground crank\ndrive crank angle = 10 * t\nsimulate t = 0 .. 1  samples 11\noutput Q" +
           std::to_string(n) + "\n";
  const Model m = parseLinkage(chain);
  const auto r = Simulator(m, {}).run(m.nominal());
  REQUIRE(r.summary.ok());
  CHECK(r.points(10, 0) == doctest::Approx(10 * std::cos(10 * M_PI / 180)));
  // a cycle through the chain is still named where it closes
  std::string cycle = chain;
  cycle.replace(cycle.find("point Q0 = (10, 0)"), 18, "point Q0 = Q77 + (0,0)");
  CHECK_THROWS_WITH_AS(parseLinkage(cycle), doctest::Contains("is defined in terms of itself"), LinkageError);
  // a flat sum of 300,000 terms: a clear error, and its syntax tree freed without recursion
  std::string sum = "units length mm  angle deg  time s\npoint O = (0, 0)\npoint A = (1";
  for (int k = 1; k < 300000; ++k) sum += " + 1";
  sum += ", 0)\nbody crank O A\nrevolute O ground crank\ndrive crank angle = 10 * t\nsimulate t = 0 .. 1  samples 11\n"
         "output A\n";
  CHECK_THROWS_WITH_AS(parseLinkage(sum), doctest::Contains("nested too deeply"), LinkageError);
  // an expression DAG a million nodes deep, built and destroyed
  {
    Expr e = Expr::parameter(0);
    for (int k = 0; k < 1000000; ++k) e = e + 1.0;
    CHECK_FALSE(e.isConstant());
  }
}

TEST_CASE("a byte-order mark, CR-only and CRLF line endings read as the plain file, a directory is named") {
  const Model plain = parseLinkage(kFourBar);
  std::string cr = kFourBar, crlf;
  for (char& c : cr)
    if (c == '\n') c = '\r';
  for (const char c : std::string(kFourBar)) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  for (const std::string& text : {std::string("\xEF\xBB\xBF") + kFourBar, cr, crlf}) {
    const Model m = parseLinkage(text);
    CHECK(m.parameterNames() == plain.parameterNames());
    CHECK(m.bodies().size() == plain.bodies().size());
    CHECK(m.nominal() == plain.nominal());
  }
  // a CR-only file's errors are still on the right line
  std::string bad = cr;
  bad.replace(bad.find("body crank"), 10, "bdy crank");
  try {
    parseLinkage(bad, "cr.linkage");
    FAIL("accepted a misspelt statement");
  } catch (const LinkageError& e) {
    CHECK(std::string(e.what()).find("unknown statement 'bdy'") != std::string::npos);
    CHECK(e.where.line > 1);
  }
  CHECK_THROWS_WITH_AS(loadLinkage(MECHSYNTH_SOURCE_DIR), doctest::Contains("is a directory, not a linkage file"),
                       std::invalid_argument);
}
