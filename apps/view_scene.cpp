// The data an animated view draws (view_page.cpp): each moving body's points
// in its own frame and its coordinates at every sample shown, so the page
// places every point as the engine did; ground points; the joints, springs,
// gears and forces by the body and local point they sit on; the outputs'
// exact positions; the drivers' travel; the driver torques where the run
// has them; a dynamic run's energies; the parameters and how the run ended.
#include "apps/view_scene.hpp"

#include <algorithm>
#include <cmath>

#include "apps/simulation_report.hpp"
#include "mechsynth/multibody/analysis/energy.hpp"
#include "mechsynth/multibody/model/geometry.hpp"

namespace mechsynth::apps {

using namespace mechsynth::multibody;
using nlohmann::json;

namespace {

// 9 significant digits: far below a pixel at any zoom a page allows, and a
// third of full precision's bytes.
double rounded(double v) {
  if (v == 0.0 || !std::isfinite(v)) return v;
  const double scale = std::pow(10.0, 8 - static_cast<int>(std::floor(std::log10(std::abs(v)))));
  return std::round(v * scale) / scale;
}

// A point as the page finds it: the body that carries it (0: ground) and its coordinates there.
json placed(const Model& m, const Geometry& g, BodyIndex b, PointIndex pt) {
  const auto& s = g.value.s[static_cast<size_t>(m.attachment(b, pt))];
  return {{"body", b.value}, {"local", {rounded(s.x()), rounded(s.y())}}, {"name", m.points()[pt.u()].name}};
}

// Where a joint is drawn: on its first moving body (a ground pivot marked so).
json jointOf(const Model& m, const Geometry& g, BodyIndex i, BodyIndex j, PointIndex at, const char* kind) {
  json o = placed(m, g, i.value != 0 ? i : j, at);
  o["kind"] = kind, o["grounded"] = i.value == 0 || j.value == 0;
  return o;
}

json elements(const Model& m, const Geometry& g, std::span<const double> p) {
  json joints = json::array();
  for (const auto& jt : m.joints()) joints.push_back(jointOf(m, g, jt.i, jt.j, jt.at, "revolute"));
  for (size_t k = 0; k < m.prismatics().size(); ++k) {
    const auto& s = m.prismatics()[k];
    json o = placed(m, g, s.j.value != 0 ? s.j : s.i, s.at);
    // the axis in the guide's frame (the guide's angle at t0 taken out)
    const double phi = s.i.value != 0 ? g.value.q0(3 * (s.i.value - 1) + 2) : 0.0;
    const auto& u = g.value.axis[k];
    o["kind"] = s.turns ? "slot" : "prismatic", o["guide"] = s.i.value;
    o["axis"] = {rounded(std::cos(-phi) * u.x() - std::sin(-phi) * u.y()),
                 rounded(std::sin(-phi) * u.x() + std::cos(-phi) * u.y())};
    joints.push_back(o);
  }
  for (const auto& gear : m.joints<GearPair>()) {
    auto centre = [&](BodyIndex b) {
      const BodyIndex on = b.value != 0 ? b : gear.carrier;
      return on.value != 0 ? placed(m, g, on, m.bodies()[on.u()].points[0]) : json{{"body", 0}, {"local", {0, 0}}};
    };
    joints.push_back({{"kind", "gear"}, {"name", gear.name}, {"a", centre(gear.a)}, {"b", centre(gear.b)},
                      {"ratio", gear.ratio}});
  }
  json springs = json::array(), forces = json::array();
  for (const auto& s : m.springs())
    springs.push_back({{"name", s.name}, {"a", placed(m, g, s.body_a, s.a)}, {"b", placed(m, g, s.body_b, s.b)}});
  for (const auto& f : m.forces())
    forces.push_back({{"name", f.name}, {"at", placed(m, g, f.body, f.at)},
                      {"value", {f.value.x.eval<double>(p), f.value.y.eval<double>(p)}}, {"in_body", f.in_body_frame}});
  return {{"joints", joints}, {"springs", springs}, {"forces", forces}};
}

json bodies(const Model& m, const Geometry& g) {
  json out = json::array();
  for (size_t b = 0; b < m.bodies().size(); ++b) {
    json pts = json::array();
    for (const auto pt : m.bodies()[b].points) pts.push_back(placed(m, g, BodyIndex(static_cast<int>(b)), pt)["local"]);
    out.push_back({{"name", m.bodies()[b].name}, {"points", pts}});
  }
  return out;
}

// The samples shown: all of them up to `most`, else evenly spaced ones (the
// first and the last kept); a position is never interpolated into the data.
std::vector<Eigen::Index> shownSamples(Eigen::Index nt, Eigen::Index most) {
  std::vector<Eigen::Index> k;
  const Eigen::Index step = nt <= most ? 1 : (nt + most - 2) / (most - 1);
  for (Eigen::Index i = 0; i < nt; i += step) k.push_back(i);
  if (nt > 0 && k.back() != nt - 1) k.push_back(nt - 1);
  return k;
}

// The first moving body that carries point pt (ground: 0).
BodyIndex carrierOf(const Model& m, PointIndex pt) {
  for (size_t b = 1; b < m.bodies().size(); ++b) {
    const auto& on = m.bodies()[b].points;
    if (std::find(on.begin(), on.end(), pt) != on.end()) return BodyIndex(static_cast<int>(b));
  }
  return kGround;
}

// Positions and angles as whole numbers of their quanta (1e-6 of the
// model's size, 1e-7 rad): a thousandth of a pixel at the page's scale, in
// a third of the digits of full precision.
constexpr double kAngleQuantum = 1e-7;
int64_t inQuanta(double v, double quantum) { return std::llround(v / quantum); }

json motion(const Model& m, const Geometry& g, const SimulationResult& r, const std::vector<Eigen::Index>& shown) {
  json t = json::array(), q = json::array(), outputs = json::array(), travel = json::array();
  const double length = 1e-6 * m.lengthScale();
  for (const auto k : shown) {
    t.push_back(rounded(r.t(k)));
    json row = json::array();
    for (Eigen::Index c = 0; c < r.q.cols(); ++c) row.push_back(inQuanta(r.q(k, c), c % 3 == 2 ? kAngleQuantum : length));
    q.push_back(row);
  }
  for (size_t o = 0; o < m.outputs().size(); ++o) {
    json x = json::array(), y = json::array();
    for (const auto k : shown)
      x.push_back(inQuanta(r.points(k, 2 * static_cast<Eigen::Index>(o)), length)),
          y.push_back(inQuanta(r.points(k, 2 * static_cast<Eigen::Index>(o) + 1), length));
    const PointIndex pt = m.outputs()[o];
    outputs.push_back({{"name", m.points()[pt.u()].name}, {"x", x}, {"y", y}, {"on", placed(m, g, carrierOf(m, pt), pt)}});
  }
  for (const auto& d : m.drivers()) {
    const bool slide = d.kind == Driver::Kind::Slide;
    const double unit = slide || m.angleUnit() == "rad" ? 1.0 : 180.0 / M_PI;
    json v = json::array();
    for (const auto k : shown) v.push_back(rounded(unit * (d.law.derivative(0, r.t(k)) - d.law.derivative(0, r.t(0)))));
    travel.push_back({{"name", d.name}, {"unit", slide ? m.lengthUnit() : m.angleUnit()}, {"travel", v}});
  }
  return {{"t", t}, {"q", q}, {"outputs", outputs}, {"drivers", travel},
          {"quanta", {{"length", length}, {"angle", kAngleQuantum}}}};
}

// The driver torques (or forces) of the run's JSON, at the samples shown.
json torques(const json& report, const std::vector<Eigen::Index>& shown) {
  json out = json::array();
  for (const char* key : {"driver_torques", "driver_forces"}) {
    if (!report.contains(key)) continue;
    for (const auto& [name, values] : report[key].items()) {
      json v = json::array();
      for (const auto k : shown) v.push_back(rounded(values.at(static_cast<size_t>(k)).get<double>()));
      out.push_back({{"name", name}, {"kind", key}, {"values", v}});
    }
  }
  return out;
}

// A dynamic run's kinetic and potential energy (less the torques' work) and
// the energy the dampers took out, at the samples shown (energy.hpp).
json energies(const Model& m, std::span<const double> p, const SimulationResult& r, const std::vector<Eigen::Index>& shown) {
  const EnergyBalance e = energyBalance(m, p, r);
  json kinetic = json::array(), potential = json::array(), lost = json::array();
  for (const auto k : shown)
    kinetic.push_back(rounded(e.kinetic(k))), potential.push_back(rounded(e.potential(k))), lost.push_back(rounded(e.lost(k)));
  return {{"kinetic", kinetic}, {"potential", potential}, {"lost", lost}};
}

}  // namespace

json targetJson(std::span<const double> t, std::span<const double> x, std::span<const double> y) {
  return {{"t", std::vector<double>(t.begin(), t.end())}, {"x", std::vector<double>(x.begin(), x.end())},
          {"y", std::vector<double>(y.begin(), y.end())}};
}

json viewScene(const Model& m, std::span<const double> p, const SimulationResult& r, const std::string& title,
               Eigen::Index most_samples, Eigen::Index most_numbers) {
  const Geometry g = computeGeometry(m, p, {});
  // a budget of numbers (150,000 is under 1 MB): a large model's page stays small
  const bool dynamic = m.analysis() == Analysis::Dynamic && r.t.size() > 0;
  const auto per_sample = static_cast<Eigen::Index>(r.q.cols() + r.points.cols()) + 1 + (dynamic ? 3 : 0);
  const auto shown = shownSamples(r.t.size(), std::max<Eigen::Index>(std::min(most_samples, most_numbers / per_sample), 2));
  json scene = motion(m, g, r, shown);
  scene["title"] = title;
  scene["length_unit"] = m.lengthUnit(), scene["angle_unit"] = m.angleUnit();
  scene["size"] = m.lengthScale();
  scene["bodies"] = bodies(m, g);
  scene.update(elements(m, g, p));
  json params = json::array();
  for (size_t k = 0; k < m.parameters().size(); ++k) params.push_back({{"name", m.parameters()[k].name}, {"value", p[k]}});
  scene["parameters"] = params;
  const json report = simulationJson(m, p, r);
  scene["torques"] = torques(report, shown);
  if (dynamic) scene["energy"] = energies(m, p, r, shown);
  scene["stop"] = {{"ok", r.summary.ok()}, {"t_end", r.summary.t_end}, {"cause", r.summary.cause},
                   {"span", {m.span().t0, m.span().t1}}};
  scene["samples_simulated"] = r.t.size();
  return scene;
}

}  // namespace mechsynth::apps
