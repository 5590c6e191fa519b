#include "apps/simulation_report.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "mechsynth/common/atomic_file.hpp"

#include "apps/svg.hpp"
#include "mechsynth/multibody/analysis/energy.hpp"
#include "mechsynth/multibody/model/geometry.hpp"
#include "mechsynth/multibody/analysis/inverse_dynamics.hpp"

namespace mechsynth::apps {

using namespace mechsynth::multibody;

namespace {
// The shortest text that reads back to the same double (to_chars: some 5x
// faster than printf's %.17g, which matters for runs of millions of samples).
void appendFull(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

// World position of point `pt` on body `b` (1-based; 0 = ground) at output row k.
Vec2<double> world(const Model& m, const Geometry& g, const SimulationResult& r, Eigen::Index k, int b, PointIndex pt) {
  const int a = m.attachment(BodyIndex(b), pt);
  const Vec2<double>& s = g.value.s[static_cast<size_t>(a)];
  if (b == 0) return s;
  const int o = 3 * (b - 1);
  const double c = std::cos(r.q(k, o + 2)), sn = std::sin(r.q(k, o + 2));
  return {r.q(k, o) + c * s.x() - sn * s.y(), r.q(k, o + 1) + sn * s.x() + c * s.y()};
}

const char* terminationName(Termination t) {
  switch (t) {
    case Termination::Success: return "success";
    case Termination::Singular: return "singular";
    case Termination::Failure: return "failure";
  }
  return "?";
}
}  // namespace

void writeSimulationCsv(const std::string& path, const Model& m, const SimulationResult& r) {
  common::AtomicFile file(path);
  std::string out = "t";
  for (auto o : m.outputs()) out += "," + m.points()[o.u()].name + ".x," + m.points()[o.u()].name + ".y";
  for (size_t b = 1; b < m.bodies().size(); ++b) {
    const auto& n = m.bodies()[b].name;
    out += "," + n + ".x," + n + ".y," + n + ".phi";
  }
  for (size_t o = 0; o < m.outputs().size(); ++o)
    for (int k : r.sens) {
      const auto& P = m.points()[m.outputs()[o].u()].name;
      const auto& q = m.parameters()[static_cast<size_t>(k)].name;
      out += ",d" + P + ".x/d" + q + ",d" + P + ".y/d" + q;
    }
  out += '\n';
  const double angle = m.angleUnit() == "deg" ? 180.0 / M_PI : 1.0;  // phi in the model's unit
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    appendFull(out, r.t(k));
    auto field = [&](double v) { out += ',', appendFull(out, v); };
    for (Eigen::Index c = 0; c < r.points.cols(); ++c) field(r.points(k, c));
    for (Eigen::Index c = 0; c < r.q.cols(); ++c) field(c % 3 == 2 ? r.q(k, c) * angle : r.q(k, c));
    for (Eigen::Index o = 0; o < static_cast<Eigen::Index>(m.outputs().size()); ++o)
      for (size_t s = 0; s < r.sens.size(); ++s) field(r.dpoints[s](k, 2 * o)), field(r.dpoints[s](k, 2 * o + 1));
    out += '\n';
    // Written in pieces: a long run's table is never all in memory as text.
    if (out.size() > (1u << 20)) file.write(out), out.clear();
  }
  file.write(out);
  file.commit();
}

namespace {

// The model as it ran: analysis, redundant rows, units, bodies, joints, parameters at p.
nlohmann::json modelJson(const Model& m, std::span<const double> p) {
  using nlohmann::json;
  json model;
  model["analysis"] = m.analysis() == Analysis::Kinematic ? "kinematic" : "dynamic";
  model["dof"] = m.dof();
  model["redundant_constraints"] = json::array();
  for (int row : m.redundantRows()) model["redundant_constraints"].push_back(m.constraintName(row));
  model["length_unit"] = m.lengthUnit();
  model["angle_unit"] = m.angleUnit();
  for (size_t b = 1; b < m.bodies().size(); ++b) {
    json body{{"name", m.bodies()[b].name}};
    for (auto pt : m.bodies()[b].points) body["points"].push_back(m.points()[pt.u()].name);
    if (m.bodies()[b].mass) body["mass"] = m.bodies()[b].mass->mass.eval<double>(p), body["inertia"] = m.bodies()[b].mass->inertia.eval<double>(p);
    model["bodies"].push_back(body);
  }
  for (const auto& jt : m.joints())
    model["joints"].push_back({{"name", jt.name}, {"point", m.points()[jt.at.u()].name},
                               {"bodies", {m.bodies()[jt.i.u()].name, m.bodies()[jt.j.u()].name}}});
  for (size_t k = 0; k < m.parameters().size(); ++k) {
    const auto& q = m.parameters()[k];
    model["parameters"].push_back(
        {{"name", q.name}, {"value", p[k]}, {"lower", q.lower}, {"upper", q.upper}, {"step", q.step}});
  }
  return model;
}

}  // namespace

nlohmann::json simulationJson(const Model& m, std::span<const double> p, const SimulationResult& r) {
  using nlohmann::json;
  json j;
  j["model"] = modelJson(m, p);
  const auto& s = r.summary;
  json run{{"termination", terminationName(s.termination())},
           {"reason", stopReasonName(s.reason)},
           {"cause", s.cause},
           {"ida_flag", s.ida_flag},
           {"t_end", s.t_end},
           {"samples", r.t.size()},
           {"steps", s.steps},
           {"rtol", s.rtol},
           {"atol_length", s.atol_length},
           {"atol_angle", s.atol_angle},
           {"residual_evals", s.residual_evals},
           {"jacobian_evals", s.jacobian_evals},
           {"newton_iterations", s.newton_iterations},
           {"newton_failures", s.newton_failures},
           {"error_test_failures", s.error_test_failures},
           {"singularity_measure", s.singularity_measure},
           {"singular_passages", s.singularPassages()},
           {"wall_s", s.wall_s},
           {"sensitivities", r.sens.size()}};
  for (size_t d = 0; d < m.drivers().size() && d < s.driver_positions.size(); ++d) {
    if (m.drivers()[d].kind == Driver::Kind::Slide) run["driver_slides"][m.drivers()[d].name] = s.driver_positions[d];
    else run["driver_angles_deg"][m.drivers()[d].name] = s.driver_positions[d] * 180.0 / M_PI;
  }
  for (const auto& ps : s.passages)
    run["passages"].push_back({{"t_enter", ps.t_enter}, {"t_leave", ps.t_leave},
                               {"smallest_singular_value", ps.smallest}, {"nearly_dependent_rows", ps.rows}});
  j["run"] = run;

  // Driver torques: the multipliers of dynamic analysis, or inverse dynamics of
  // a kinematic run when the bodies have masses.
  const bool masses = std::any_of(m.bodies().begin() + 1, m.bodies().end(), [](const Body& b) { return b.mass.has_value(); });
  if (r.t.size() > 0 && (m.analysis() == Analysis::Dynamic || masses)) {
    const Eigen::MatrixXd lambda = modelMultipliers(m, p, r);
    if (!m.redundantRows().empty())
      j["joint_forces_note"] = "the model has redundant constraints: their reactions are not unique; these are the split of least norm";
    // A revolute's rows carry +I for body i and -I for body j: it pushes body j with +lambda.
    for (size_t k = 0; k < m.joints().size(); ++k) {
      const auto& jt = m.joints()[k];
      std::vector<double> fx, fy;
      for (Eigen::Index row = 0; row < lambda.rows(); ++row) {
        const Eigen::Index c = m.jointRow(JointIndex(static_cast<int>(k)));
        fx.push_back(lambda(row, c));
        fy.push_back(lambda(row, c + 1));
      }
      j["joint_forces"][jt.name] = {{"on", m.bodies()[jt.j.u()].name}, {"from", m.bodies()[jt.i.u()].name},
                                    {"fx", fx}, {"fy", fy}};
    }
    // A gear pair's row has +1 at body b's angle: it turns body b with the torque -lambda.
    for (size_t k = 0; k < m.joints<GearPair>().size(); ++k) {
      const auto& gear = m.joints<GearPair>()[k];
      const Eigen::Index c = m.jointRow(GearIndex(static_cast<int>(k)));
      std::vector<double> torque;
      for (Eigen::Index row = 0; row < lambda.rows(); ++row) torque.push_back(-lambda(row, c));
      j["gear_torques"][gear.name] = {{"on", m.bodies()[gear.b.u()].name}, {"torque", torque}};
    }
    const Eigen::MatrixXd tau = driverTorques(m, lambda);
    for (size_t d = 0; d < m.drivers().size(); ++d) {
      std::vector<double> v(static_cast<size_t>(tau.rows()));
      for (Eigen::Index k = 0; k < tau.rows(); ++k) v[static_cast<size_t>(k)] = tau(k, static_cast<Eigen::Index>(d));
      j[m.drivers()[d].kind == Driver::Kind::Slide ? "driver_forces" : "driver_torques"][m.drivers()[d].name] = v;
    }
  }
  if (m.analysis() == Analysis::Dynamic && r.t.size() > 0) {
    const EnergyBalance e = energyBalance(m, p, r);
    j["energy"] = {{"initial", e.initial}, {"max_drift", e.max_drift}, {"max_kinetic", e.max_kinetic},
                   {"relative_drift", e.relative()}, {"dissipated", e.dissipated},
                   {"note", "kinetic + potential (gravity, springs, world-fixed forces) - work of constant torques"
                            " + dissipated by dampers (less body-fixed forces' work, Simpson's rule on the samples)"}};
  }
  return j;
}

void drawPose(SvgCanvas& c, const Model& m, const Geometry& g, const SimulationResult& r, Eigen::Index k,
              const std::string& stroke, const std::string& fill, const std::string& dash) {
  std::vector<double> bx, by;
  for (size_t b = 1; b < m.bodies().size(); ++b) {
    bx.clear(), by.clear();
    for (auto pt : m.bodies()[b].points) {
      const Vec2<double> w = world(m, g, r, k, static_cast<int>(b), pt);
      bx.push_back(w.x()), by.push_back(w.y());
    }
    const Style s{stroke, 2.5, bx.size() > 2 ? fill : "none", 0.9, dash};
    if (bx.size() > 2) c.polygon(bx, by, s); else c.polyline(bx, by, s);
  }
  for (const auto& j : m.joints()) {
    const int b = j.i.value != 0 ? j.i.value : j.j.value;
    const Vec2<double> w = world(m, g, r, k, b, j.at);
    if (j.i.value == 0 || j.j.value == 0) c.triangle(w.x(), w.y(), 7, Style{stroke, 1.2, "#bbb", 1.0, ""});
    c.circle(w.x(), w.y(), 3.5, Style{stroke, 1.2, "white", 1.0, ""});
  }
}

namespace {

// The slide joints at the first sample: a prismatic joint's guide line
// through the slider's point and the slider as a square; a pin in a slot,
// the slot as a band along the axis and the pin as a circle in it.
void drawSlides(SvgCanvas& c, const Model& m, const Geometry& g, const SimulationResult& r) {
  for (size_t k = 0; k < m.prismatics().size(); ++k) {
    const auto& j = m.prismatics()[k];
    const double phi = j.i.value != 0 ? g.value.q0(3 * (j.i.value - 1) + 2) : 0.0;
    const Vec2<double>& u = g.value.axis[k];
    const Vec2<double> a(std::cos(phi) * u.x() - std::sin(phi) * u.y(), std::sin(phi) * u.x() + std::cos(phi) * u.y());
    const Vec2<double> w = world(m, g, r, 0, j.j.value != 0 ? j.j.value : j.i.value, j.at);
    const double L = 1.5 * m.lengthScale();
    if (j.turns) {
      c.polyline({w.x() - L * a.x(), w.x() + L * a.x()}, {w.y() - L * a.y(), w.y() + L * a.y()},
                 Style{"#999", 7.0, "none", 0.5, ""});
      c.circle(w.x(), w.y(), 4.0, Style{"#222", 1.2, "#fff", 1.0, ""});
      continue;
    }
    c.polyline({w.x() - L * a.x(), w.x() + L * a.x()}, {w.y() - L * a.y(), w.y() + L * a.y()},
               Style{"#555", 1.2, "none", 1.0, "6,4"});
    const double h = 0.06 * m.lengthScale();
    c.polygon({w.x() - h, w.x() + h, w.x() + h, w.x() - h}, {w.y() - h, w.y() - h, w.y() + h, w.y() + h},
              Style{"#222", 1.2, "#bbb", 1.0, ""});
  }
}

// Each gear pair as a dotted line between its two bodies' first points (a
// gear on ground, a fixed sun: the carrier's first point), labelled with its ratio.
void drawGears(SvgCanvas& c, const Model& m, const Geometry& g, const SimulationResult& r) {
  for (const auto& gear : m.joints<GearPair>()) {
    auto centre = [&](BodyIndex b) {
      const BodyIndex on = b.value != 0 ? b : gear.carrier;
      return on.value != 0 ? world(m, g, r, 0, on.value, m.bodies()[on.u()].points[0]) : Vec2<double>(0.0, 0.0);
    };
    const Vec2<double> pa = centre(gear.a), pb = centre(gear.b);
    c.polyline({pa.x(), pb.x()}, {pa.y(), pb.y()}, Style{"#9467bd", 2.0, "none", 1.0, "1,3"});
    char label[64];
    std::snprintf(label, sizeof label, "%s %g:1", gear.name.c_str(), gear.ratio);
    c.text(0.5 * (pa.x() + pb.x()), 0.5 * (pa.y() + pb.y()), label, 10);
  }
}

// The springs (dashed lines between their ends) and the point forces
// (arrows along them, their length showing the direction only).
void drawForces(SvgCanvas& c, const Model& m, const Geometry& g, const SimulationResult& r, std::span<const double> p) {
  // a spring-damper as a thin dashed line between its ends
  for (const auto& sp : m.springs()) {
    const Vec2<double> a = world(m, g, r, 0, sp.body_a.value, sp.a), b = world(m, g, r, 0, sp.body_b.value, sp.b);
    c.polyline({a.x(), b.x()}, {a.y(), b.y()}, Style{"#2ca02c", 1.5, "none", 1.0, "3,3"});
  }
  // a point force as an arrow along it (its length shows the direction only)
  for (const auto& f : m.forces()) {
    const Vec2<double> at = world(m, g, r, 0, f.body.value, f.at);
    Vec2<double> d(f.value.x.eval<double>(p), f.value.y.eval<double>(p));
    if (f.in_body_frame) {
      const double phi = r.q(0, 3 * (f.body.value - 1) + 2);
      d = Vec2<double>(std::cos(phi) * d.x() - std::sin(phi) * d.y(), std::sin(phi) * d.x() + std::cos(phi) * d.y());
    }
    if (!(d.norm() > 0.0)) continue;
    d *= 0.4 * m.lengthScale() / d.norm();
    const Vec2<double> tip = at + d, back = -0.25 * d, side(-0.12 * d.y(), 0.12 * d.x());
    const Style red{"#d62728", 2.0, "none", 1.0, ""};
    c.polyline({at.x(), tip.x()}, {at.y(), tip.y()}, red);
    c.polyline({tip.x() + back.x() + side.x(), tip.x(), tip.x() + back.x() - side.x()},
               {tip.y() + back.y() + side.y(), tip.y(), tip.y() + back.y() - side.y()}, red);
    c.text(tip.x(), tip.y(), f.name, 10);
  }
}

// Each point's name beside it, on the first moving body that carries it.
void labelPoints(SvgCanvas& c, const Model& m, const Geometry& g, const SimulationResult& r) {
  for (const auto& pt : m.points()) {
    for (size_t b = 1; b < m.bodies().size(); ++b) {
      const auto& bp = m.bodies()[b].points;
      if (std::find(bp.begin(), bp.end(), PointIndex(static_cast<int>(&pt - &m.points()[0]))) == bp.end()) continue;
      const Vec2<double> w = world(m, g, r, 0, static_cast<int>(b), PointIndex(static_cast<int>(&pt - &m.points()[0])));
      c.text(w.x(), w.y(), pt.name, 11);
      break;
    }
  }
}

}  // namespace

std::string mechanismSvg(const Model& m, std::span<const double> p, const SimulationResult& r, int ghosts) {
  const Geometry g = computeGeometry(m, p, {});
  std::vector<double> xs, ys;
  const Eigen::Index nt = r.t.size();
  auto bodyPolygon = [&](size_t b, Eigen::Index k, std::vector<double>& x, std::vector<double>& y) {
    x.clear(), y.clear();
    for (auto pt : m.bodies()[b].points) {
      const Vec2<double> w = world(m, g, r, k, static_cast<int>(b), pt);
      x.push_back(w.x()), y.push_back(w.y());
    }
  };
  std::vector<double> bx, by;
  for (Eigen::Index k = 0; k < nt; ++k)
    for (size_t b = 1; b < m.bodies().size(); ++b) {
      bodyPolygon(b, k, bx, by);
      xs.insert(xs.end(), bx.begin(), bx.end());
      ys.insert(ys.end(), by.begin(), by.end());
    }
  for (auto pt : m.bodies()[0].points) {
    const auto& s = g.value.s[static_cast<size_t>(m.attachment(kGround, pt))];
    xs.push_back(s.x()), ys.push_back(s.y());
  }
  const auto [x0, x1] = paddedRange(xs);
  const auto [y0, y1] = paddedRange(ys);
  SvgCanvas c(x0, x1, y0, y1);
  char t0[32];
  std::snprintf(t0, sizeof t0, "%g", r.t.size() ? r.t(0) : m.span().t0);
  c.title(r.summary.ok() ? std::string("mechanism at t = ") + t0 + " s and traced outputs"
                         : "run ended early: " + r.summary.cause.substr(0, 80));
  c.axisLabels("x [" + m.lengthUnit() + "]", "y [" + m.lengthUnit() + "]");
  static const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  const int n = static_cast<int>(nt);
  for (int gk = 1; gk <= ghosts && n > 1; ++gk) {
    const Eigen::Index k = static_cast<Eigen::Index>(static_cast<double>(gk) * (n - 1) / (ghosts + 1));
    for (size_t b = 1; b < m.bodies().size(); ++b) {
      bodyPolygon(b, k, bx, by);
      Style s{"#999", 1.0, "none", 0.45, ""};
      if (bx.size() > 2) c.polygon(bx, by, s); else c.polyline(bx, by, s);
    }
  }
  std::vector<std::pair<std::string, Style>> legend;
  for (size_t o = 0; o < m.outputs().size(); ++o) {
    std::vector<double> tx(static_cast<size_t>(nt)), ty(static_cast<size_t>(nt));
    for (Eigen::Index k = 0; k < nt; ++k)
      tx[static_cast<size_t>(k)] = r.points(k, 2 * static_cast<Eigen::Index>(o)),
      ty[static_cast<size_t>(k)] = r.points(k, 2 * static_cast<Eigen::Index>(o) + 1);
    Style s{colors[o % 6], 2.0, "none", 1.0, ""};
    c.polyline(tx, ty, s);
    legend.emplace_back("trace of " + m.points()[m.outputs()[o].u()].name, s);
  }
  if (nt > 0) {
    drawPose(c, m, g, r, 0, "#222", "#dde6f0");
    drawSlides(c, m, g, r);
    drawGears(c, m, g, r);
    drawForces(c, m, g, r, p);
    labelPoints(c, m, g, r);
  }
  legend.emplace_back("mechanism at t0", Style{"#222", 2.5, "none", 1.0, ""});
  if (ghosts > 0) legend.emplace_back("intermediate poses", Style{"#999", 1.0, "none", 0.6, ""});
  c.legend(legend);
  return c.str();
}

}  // namespace mechsynth::apps
