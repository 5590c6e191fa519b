#include "multibody/random_linkages.hpp"

#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <vector>

namespace mechsynth::test {

const char* familyName(LinkageFamily f) {
  switch (f) {
    case LinkageFamily::FourBar: return "four-bar";
    case LinkageFamily::WattSixBar: return "Watt six-bar";
    case LinkageFamily::StephensonSixBar: return "Stephenson six-bar";
    case LinkageFamily::JansenChain: return "Jansen-like chain";
    case LinkageFamily::SwingingFourBar: return "four-bar under gravity";
    case LinkageFamily::DoublePendulum: return "double pendulum";
    case LinkageFamily::SlottedLever: return "slotted lever";
    case LinkageFamily::GearedFiveBar: return "geared five-bar";
  }
  return "?";
}

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Vec {
  double x = 0, y = 0;
};
Vec operator+(Vec a, Vec b) { return {a.x + b.x, a.y + b.y}; }
Vec operator-(Vec a, Vec b) { return {a.x - b.x, a.y - b.y}; }
double norm(Vec a) { return std::hypot(a.x, a.y); }
Vec polar(double r, double deg) { return {r * std::cos(deg * kPi / 180), r * std::sin(deg * kPi / 180)}; }
double angleDeg(Vec a) { return std::atan2(a.y, a.x) * 180 / kPi; }

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.12g", v);
  return b;
}

// Writes a linkage in world millimetres and degrees, converted to the file's
// units; every number may become a parameter.
class Writer {
 public:
  explicit Writer(std::uint64_t seed) : rng_(seed) {
    unit_ = coin(0.5) ? 1.0 : 1e-3;
    deg_ = coin(0.5);
    param_chance_ = uniform(0.25, 0.6);
  }
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  bool coin(double p) { return std::uniform_real_distribution<double>(0, 1)(rng_) < p; }
  double sign() { return coin(0.5) ? 1.0 : -1.0; }
  bool degrees() const { return deg_; }
  double unit() const { return unit_; }

  /// A length [mm] in the file's unit, perhaps a parameter of +-4 %.
  std::string length(double mm) { return value(mm * unit_, 0.04 * std::abs(mm * unit_)); }
  /// A coordinate [mm]: as a length, its range at least +-2 mm.
  std::string coordinate(double mm) { return value(mm * unit_, std::max(0.04 * std::abs(mm), 2.0) * unit_); }
  /// An angle [deg] in the file's unit, perhaps a parameter of +-3 deg.
  std::string angle(double deg) { return value(deg_ ? deg : deg * kPi / 180, deg_ ? 3.0 : 3.0 * kPi / 180); }

  void point(const std::string& name, const std::string& expr, Vec at) {
    points_ << "point " << name << " = " << expr << "\n";
    world_.push_back({name, at});
  }
  Vec at(const std::string& name) const {
    for (const auto& [n, v] : world_)
      if (n == name) return v;
    return {};
  }
  void groundPoint(const std::string& name, Vec at) {
    point(name, "(" + coordinate(at.x) + ", " + coordinate(at.y) + ")", at);
  }
  /// The point at distance |N - P| from P and |N - Q| from Q on the side of
  /// P -> Q that `side` says, N = P + a (PQ turned by side * apex).
  void dyad(const std::string& name, const std::string& P, const std::string& Q, double side) {
    const Vec p = at(P), q = at(Q), d = q - p;
    const double L = norm(d), a = L * uniform(0.6, 0.95), apex = uniform(40, 75) * side;
    const Vec n = p + polar(a, angleDeg(d) + apex);
    const double sideValue = side * (coin(0.7) ? 1.0 : uniform(0.5, 3.0));  // only its sign counts
    point(name, "intersect(" + P + ", " + length(a) + ", " + Q + ", " + length(norm(n - q)) + ", " + num(sideValue) +
                    ")",
          n);
  }
  /// A point rigidly placed on the body carrying P and Q, one of three ways.
  void onBody(const std::string& name, const std::string& P, const std::string& Q) {
    const Vec p = at(P), q = at(Q), d = q - p;
    const double r = norm(d) * uniform(0.3, 0.8), off = uniform(-60, 60);
    const Vec n = p + polar(r, angleDeg(d) + off);
    switch (std::uniform_int_distribution<int>(0, 2)(rng_)) {
      case 0:  // a rigid triangle
        point(name, "intersect(" + P + ", " + length(r) + ", " + Q + ", " + length(norm(n - q)) + ", " +
                        num(off >= 0 ? 1.0 : -1.0) + ")",
              n);
        break;
      case 1:
        point(name, P + " + polar(" + length(r) + ", atan2(" + Q + ".y - " + P + ".y, " + Q + ".x - " + P + ".x) + " +
                        angle(off) + ")",
              n);
        break;
      default: {  // along P -> Q, then across it, through dist and hypot
        const double along = r * std::cos(off * kPi / 180), across = r * std::sin(off * kPi / 180);
        point(name, P + " + (" + Q + " - " + P + ") * (" + length(along) + " / dist(" + P + ", " + Q + ")) + (" + P +
                        ".y - " + Q + ".y, " + Q + ".x - " + P + ".x) * (" + length(across) + " / hypot(" + Q +
                        ".x - " + P + ".x, " + Q + ".y - " + P + ".y))",
              n);
      }
    }
  }
  void line(const std::string& s) { rest_ << s << "\n"; }
  /// "mass M inertia J" of a bar of length L [mm] (kg and kg * length^2).
  std::string massOf(double L_mm) {
    const double m = uniform(0.5, 2.0), L = L_mm * unit_;
    return "mass " + num(m) + " inertia " + num(m * L * L / 12.0);
  }
  std::string text() {
    std::ostringstream os;
    os << "units length " << (unit_ == 1.0 ? "mm" : "m") << "  angle " << (deg_ ? "deg" : "rad")
       << "  time s  mass kg\n"
       << params_.str() << points_.str() << rest_.str();
    return os.str();
  }

 private:
  std::string value(double v, double halfWidth) {
    if (!coin(param_chance_)) return num(v);
    std::string name = std::to_string(++nparams_);
    name.insert(name.begin(), 'p');  // (not "p" + ...: GCC 12's -Wrestrict false positive, bug 105651)
    params_ << "param " << name << " = " << num(v) << " in [" << num(v - halfWidth) << ", " << num(v + halfWidth)
            << "]\n";
    return name;
  }
  std::mt19937_64 rng_;
  double unit_ = 1.0, param_chance_ = 0.4;
  bool deg_ = true;
  int nparams_ = 0;
  std::ostringstream params_, points_, rest_;
  std::vector<std::pair<std::string, Vec>> world_;
};

// O1, the crank pin A, O2 and the dyad's B (a closed four-bar's points).
void fourBarPoints(Writer& w) {
  const Vec O1{w.uniform(-20, 20), w.uniform(-20, 20)};
  w.groundPoint("O1", O1);
  const double r = w.uniform(18, 30), th = w.uniform(0, 360);
  const Vec A = O1 + polar(r, th);
  if (w.coin(0.5)) w.point("A", "O1 + polar(" + w.length(r) + ", " + w.angle(th) + ")", A);
  else w.groundPoint("A", A);  // absolute coordinates
  w.groundPoint("O2", O1 + polar(w.uniform(90, 120), w.uniform(-25, 25)));
  w.dyad("B", "A", "O2", w.sign());
}

// The ground pivot O1 within +-spread of the origin and the crank pin A at
// a radius in [rlo, rhi], in polar form: A's position.
Vec crankPin(Writer& w, double spread, double rlo, double rhi) {
  const Vec O1{w.uniform(-spread, spread), w.uniform(-spread, spread)};
  w.groundPoint("O1", O1);
  const double r = w.uniform(rlo, rhi), th = w.uniform(0, 360);
  const Vec A = O1 + polar(r, th);
  w.point("A", "O1 + polar(" + w.length(r) + ", " + w.angle(th) + ")", A);
  return A;
}

void crankDrive(Writer& w) {
  const double sweep = (w.coin(0.5) ? 360.0 : w.uniform(90, 200)) * w.sign();
  w.line("drive crank angle = " + (w.degrees() ? num(sweep) : num(sweep * kPi / 180)) + " * t");
  w.line("simulate t = 0 .. 1  samples " + std::to_string(static_cast<int>(w.uniform(40, 120))));
}

void dynamicEnd(Writer& w) {
  w.line("gravity (0, " + num(-9810.0 * w.unit()) + ")");
  w.line("simulate t = 0 .. " + num(w.uniform(0.2, 0.5)) + "  samples 51");
}

// A four-bar with a coupler point: crank-driven, or swinging under gravity.
void fourBar(Writer& w, bool driven) {
  auto dist = [&](const char* a, const char* b) { return norm(w.at(a) - w.at(b)); };
  fourBarPoints(w);
  w.onBody("P", "A", "B");
  if (driven) {
    w.line("body crank O1 A\nbody coupler A B P\nbody rocker O2 B");
  } else {
    w.line("body crank O1 A " + w.massOf(dist("O1", "A")) + "\nbody coupler A B P " + w.massOf(dist("A", "B")) +
           "\nbody rocker O2 B " + w.massOf(dist("O2", "B")));
  }
  w.line("revolute O1 ground crank\nrevolute A crank coupler\nrevolute B coupler rocker\nrevolute O2 rocker ground");
  if (driven) crankDrive(w);
  else dynamicEnd(w);
  w.line("output P");
}

// A Watt or a Stephenson six-bar: a four-bar and a second dyad.
void sixBar(Writer& w, bool watt) {
  fourBarPoints(w);
  // Watt: the second dyad hangs on the rocker; Stephenson: on the coupler.
  if (watt) w.onBody("C", "O2", "B");
  else w.onBody("C", "A", "B");
  w.groundPoint("O3", w.at("C") + polar(w.uniform(80, 110), w.uniform(0, 360)));
  w.dyad("D", "C", "O3", w.sign());
  w.onBody("P", "C", "D");
  w.line(watt ? "body crank O1 A\nbody coupler A B\nbody rocker O2 B C"
              : "body crank O1 A\nbody coupler A B C\nbody rocker O2 B");
  w.line("body link C D P\nbody output O3 D");
  w.line("revolute O1 ground crank\nrevolute A crank coupler\nrevolute B coupler rocker\nrevolute O2 rocker ground");
  w.line(std::string("revolute C ") + (watt ? "rocker" : "coupler") +
         " link\nrevolute D link output\nrevolute O3 output ground");
  crankDrive(w);
  w.line("output P");
}

void jansenChain(Writer& w) {
  // Two dyads from the crank pin to one ground pivot, on either side, and
  // a third between them that carries the foot.
  crankPin(w, 10, 12, 18);
  w.groundPoint("O2", w.at("O1") + polar(w.uniform(50, 65), w.uniform(160, 200)));
  w.dyad("B", "A", "O2", 1.0);
  w.dyad("C", "A", "O2", -1.0);
  w.onBody("E", "O2", "B");
  w.dyad("D", "E", "C", w.sign());
  w.onBody("F", "C", "D");
  w.line("body crank O1 A\nbody upper A B\nbody lower A C\nbody back O2 B E\nbody front O2 C");
  w.line("body thigh E D\nbody foot C D F");
  w.line("revolute O1 ground crank\nrevolute A crank upper\nrevolute A crank lower\nrevolute B upper back");
  w.line("revolute O2 back ground\nrevolute C lower front\nrevolute O2 front ground\nrevolute E back thigh");
  w.line("revolute D thigh foot\nrevolute C foot front");
  crankDrive(w);
  w.line("output F");
}

void slottedLever(Writer& w) {
  // The crank's pin A slides and turns in a slot of a lever pivoted at
  // O2, the slot's axis toward O2 or at a fixed angle (then off the
  // pivot by as much as A's parameters move it): a quick-return drive.
  const Vec A = crankPin(w, 20, 15, 25);
  w.groundPoint("O2", w.at("O1") + polar(w.uniform(45, 70), w.uniform(0, 360)));
  const double len = w.uniform(90, 130);
  const Vec O2 = w.at("O2"), L = O2 + polar(len, angleDeg(A - O2));
  // L's distance only frames the lever: a number, not a parameter (it would move nothing)
  w.point("L", "O2 + (A - O2) * (" + num(len * w.unit()) + " / dist(A, O2))", L);
  w.onBody("P", "O2", "L");
  w.line("body crank O1 A\nbody lever O2 L P");
  w.line("revolute O1 ground crank\nrevolute O2 lever ground");
  const double axis = angleDeg(A - O2);
  w.line(w.coin(0.5) ? std::string("slot A lever crank toward O2")
                     : "slot A lever crank angle " + (w.degrees() ? num(axis) : num(axis * kPi / 180)));
  crankDrive(w);
  w.line("output P");
}

void gearedFiveBar(Writer& w) {
  // Two cranks on ground pivots 55-70 apart, coupled by a gear pair, and
  // two links meeting at P; the links' lengths keep every crank angle
  // assembled (|AB| within 36 of the pivots' distance, the links' sum
  // above it and their difference below).
  const Vec A = crankPin(w, 15, 12, 18);
  w.groundPoint("O2", w.at("O1") + polar(w.uniform(55, 70), w.uniform(-20, 20)));
  const double r2 = w.uniform(12, 18), th2 = w.uniform(0, 360);
  const Vec B = w.at("O2") + polar(r2, th2);
  w.point("B", "O2 + polar(" + w.length(r2) + ", " + w.angle(th2) + ")", B);
  const double l3 = w.uniform(60, 72), l4 = l3 + w.uniform(-6, 6), side = w.sign();
  const Vec d = B - A;
  const double L = norm(d), x = (l3 * l3 - l4 * l4 + L * L) / (2 * L), y = std::sqrt(l3 * l3 - x * x);
  const Vec u{d.x / L, d.y / L}, P{A.x + x * u.x - side * y * u.y, A.y + x * u.y + side * y * u.x};
  w.point("P", "intersect(A, " + w.length(l3) + ", B, " + w.length(l4) + ", " + num(side) + ")", P);
  w.line("body crank O1 A\nbody crank2 O2 B\nbody link3 A P\nbody link4 B P");
  w.line("revolute O1 ground crank\nrevolute O2 ground crank2\nrevolute A crank link3\nrevolute B crank2 link4");
  w.line("revolute P link3 link4");
  const double ratios[] = {-1.0, -2.0, -0.5, 1.5, -1.25};
  w.line("gear mesh crank crank2 ratio " + num(ratios[static_cast<int>(w.uniform(0, 4.999))]));
  crankDrive(w);
  w.line("output P");
}

void doublePendulum(Writer& w) {
  w.groundPoint("O", {w.uniform(-20, 20), w.uniform(-20, 20)});
  const double l1 = w.uniform(80, 150), l2 = w.uniform(60, 120), t1 = w.uniform(-170, -10), t2 = w.uniform(-170, 0);
  w.point("A", "O + polar(" + w.length(l1) + ", " + w.angle(t1) + ")", w.at("O") + polar(l1, t1));
  w.point("B", "A + polar(" + w.length(l2) + ", " + w.angle(t2) + ")", w.at("A") + polar(l2, t2));
  w.line("body upper O A " + w.massOf(l1) + "\nbody lower A B " + w.massOf(l2));
  w.line("revolute O ground upper\nrevolute A upper lower");
  dynamicEnd(w);
  w.line("output B");
}

}  // namespace

std::string randomLinkage(LinkageFamily family, std::uint64_t seed) {
  Writer w(seed);
  switch (family) {
    case LinkageFamily::FourBar: fourBar(w, true); break;
    case LinkageFamily::SwingingFourBar: fourBar(w, false); break;
    case LinkageFamily::WattSixBar: sixBar(w, true); break;
    case LinkageFamily::StephensonSixBar: sixBar(w, false); break;
    case LinkageFamily::JansenChain: jansenChain(w); break;
    case LinkageFamily::SlottedLever: slottedLever(w); break;
    case LinkageFamily::GearedFiveBar: gearedFiveBar(w); break;
    case LinkageFamily::DoublePendulum: doublePendulum(w); break;
  }
  return w.text();
}

}  // namespace mechsynth::test
