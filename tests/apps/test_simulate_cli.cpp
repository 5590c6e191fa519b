// Every example through `mechsynth simulate`, each with a key number checked
// against a closed form or a conservation law; exit codes and messages for
// bad input and singular mechanisms.
#include <doctest/doctest.h>

#include "closed_forms.hpp"

#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/synth/reference/fourbar_closed_form.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"
#include "../multibody/format/malformed_linkages.hpp"
#include "cli_runs.hpp"
#include "scratch_folder.hpp"

namespace fs = std::filesystem;
using namespace mechsynth;

namespace {

using testing::CliRun;
using testing::Csv;
using testing::kExamples;
using testing::readCsv;
using testing::readJson;
using Run = CliRun;

fs::path scratch() {
  return mechsynth::testing::scratchFolder("mechsynth_cli");
}

Run runCli(const std::string& args) { return testing::runMechsynth(args, scratch()); }

Run simulateExample(const std::string& name, const std::string& extra = "") {
  const fs::path base = scratch() / name;
  const Run r = runCli("simulate " + kExamples + name + ".linkage --csv " + base.string() + ".csv --json " +
                          base.string() + ".json --svg " + base.string() + ".svg " + extra);
  CHECK_MESSAGE(r.code == 0, std::string(name) << ": " << r.err);
  std::ifstream svg(base.string() + ".svg");
  std::string head;
  std::getline(svg, head);
  CHECK(head.rfind("<svg", 0) == 0);
  return r;
}


}  // namespace

TEST_CASE("simulate fourbar_paper --set ... --sensitivities reproduces the closed form and its Jacobian") {
  std::mt19937_64 rng(99);
  const char* names[6] = {"xA", "yA", "xB", "yB", "xO2", "yO2"};
  const synth::FourBarClosedForm cf;
  for (const auto& p : synth::sampleValidPaperSets(rng, 8)) {
    std::string sets;
    for (int k = 0; k < 6; ++k) {
      char buf[64];
      std::snprintf(buf, sizeof buf, " --set %s=%.17g", names[k], p[static_cast<size_t>(k)]);
      sets += buf;
    }
    const fs::path out = scratch() / "fb.csv";
    const Run r = runCli("simulate " + kExamples + "fourbar_paper.linkage" + sets + " --csv " + out.string() +
                            " --sensitivities");
    REQUIRE_MESSAGE(r.code == 0, r.err);
    const Csv csv = readCsv(out);
    Eigen::MatrixXd E, J;
    REQUIRE(cf.trajectoryJacobian(p, E, J));
    REQUIRE(csv["E.x"].size() == 500);
    double eE = 0.0, eJ = 0.0;
    for (size_t i = 0; i < 500; ++i) {
      eE = std::max({eE, std::abs(csv["E.x"][i] - E(static_cast<Eigen::Index>(i), 0)),
                     std::abs(csv["E.y"][i] - E(static_cast<Eigen::Index>(i), 1))});
      for (int k = 0; k < 6; ++k) {
        const std::string q = names[k];
        eJ = std::max({eJ, std::abs(csv["dE.x/d" + q][i] - J(2 * static_cast<Eigen::Index>(i), k)),
                       std::abs(csv["dE.y/d" + q][i] - J(2 * static_cast<Eigen::Index>(i) + 1, k))});
      }
    }
    CHECK(eE < 1e-6);
    CHECK(eJ / J.cwiseAbs().maxCoeff() < 1e-6);
  }
}

TEST_CASE("example: pendulum period against the elliptic integral, energy conserved") {
  simulateExample("pendulum", "--rtol 1e-11");
  const Csv c = readCsv(scratch() / "pendulum.csv");
  // upward crossings of the bottom (phi = -90 deg), linear between samples:
  // at the bottom the angular acceleration vanishes, so the error is third order
  std::vector<double> up;
  const auto& t = c["t"];
  const auto& phi = c["rod.phi"];  // degrees, the file's angle unit
  for (size_t k = 0; k + 1 < t.size(); ++k) {
    const double f0 = phi[k] + 90, f1 = phi[k + 1] + 90;
    if (f0 < 0 && f1 >= 0) up.push_back(t[k] + (t[k + 1] - t[k]) * (-f0) / (f1 - f0));
  }
  REQUIRE(up.size() >= 2);
  const double m = 2, L = 1000, J = 200000, g = 9810, th0 = 120 * M_PI / 180;
  const double period = 4 * std::sqrt((J + m * L * L) / (m * g * L)) * mechsynth::testing::ellipticK(std::sin(th0 / 2));
  MESSAGE("pendulum period " << up[1] - up[0] << " s, closed form " << period << " s");
  CHECK(std::abs(up[1] - up[0] - period) / period < 1e-6);
  const auto j = readJson(scratch() / "pendulum.json");
  CHECK(j["energy"]["relative_drift"].get<double>() < 1e-6);
}

TEST_CASE("examples: energy conserved (double pendulum, four-bar under gravity, spring and torque)") {
  for (const char* name : {"double_pendulum", "fourbar_gravity", "crank_rocker_spring"}) {
    simulateExample(name);
    const auto j = readJson(scratch() / (std::string(name) + ".json"));
    const double drift = j["energy"]["relative_drift"].get<double>();
    MESSAGE(std::string(name) << ": relative energy drift " << drift);
    CHECK(drift < 1e-6);
    CHECK(j["run"]["termination"] == "success");
  }
}

TEST_CASE("example: the A02 N-four-bar (N = 2) runs its 10 s through 8 singular configurations, energy kept") {
  const Run r = simulateExample("nfourbar_2");
  CHECK(r.code == 0);
  CHECK(r.err.find("8 singular configurations passed in the damped form") != std::string::npos);
  const auto j = readJson(scratch() / "nfourbar_2.json");
  CHECK(j["run"]["termination"] == "success");
  CHECK(j["run"]["singular_passages"] == 8);
  CHECK(j["run"]["passages"].size() == 8);
  CHECK(j["run"]["passages"][0]["nearly_dependent_rows"] == nlohmann::json::array({"revolute 'B0' (x)", "revolute 'B1_2' (x)"}));
  CHECK(r.err.find("note: a singular configuration passed in the damped form from t = ") != std::string::npos);
  CHECK(j["run"]["t_end"].get<double>() == doctest::Approx(10.0));
  CHECK(j["energy"]["relative_drift"].get<double>() < 1e-6);
}

TEST_CASE("example: the coupling rod's redundant row is named, and its cranks share the load by least norm") {
  const Run r = simulateExample("coupling_rod");
  CHECK(r.code == 0);
  CHECK(r.err.find("note: redundant constraints left out of the solve (they hold along the motion): revolute 'A3' (y)") !=
        std::string::npos);
  const auto j = readJson(scratch() / "coupling_rod.json");
  CHECK(j["model"]["redundant_constraints"] == nlohmann::json::array({"revolute 'A3' (y)"}));
  CHECK(j["joint_forces_note"].get<std::string>().find("least norm") != std::string::npos);
  // the three identical wheels: the split of least norm loads their pivots alike
  const auto& f = j["joint_forces"];
  for (size_t k = 0; k < f["O1"]["fx"].size(); k += 40)
    for (const char* c : {"fx", "fy"}) {
      const double a = f["O1"][c][k].get<double>(), b = f["O2"][c][k].get<double>(), d = f["O3"][c][k].get<double>();
      CHECK(std::abs(a - b) <= 1e-9 * (std::abs(a) + 1.0));
      CHECK(std::abs(a - d) <= 1e-9 * (std::abs(a) + 1.0));
    }
}

TEST_CASE("example: the Peaucellier-Lipkin point stays on its line within 1e-9") {
  simulateExample("peaucellier", "--rtol 1e-12");
  const Csv c = readCsv(scratch() / "peaucellier.csv");
  double dev = 0.0;
  for (double x : c["P.x"]) dev = std::max(dev, std::abs(x - 262.5));  // (l^2 - s^2) / (2 r)
  MESSAGE("Peaucellier: max |P.x - 262.5| = " << dev << " mm");
  CHECK(dev < 1e-9);
  CHECK(c["P.x"].size() == 241);
}

TEST_CASE("example: the Chebyshev lambda's coupler point matches the four-bar closed form") {
  simulateExample("chebyshev_lambda", "--rtol 1e-11");
  const Csv c = readCsv(scratch() / "chebyshev_lambda.csv");
  // P = A + 2 (B - A) = 4 E - 3 A with E the coupler midpoint of the closed form
  const double Bx = c["P.x"][0] / 2, By = (c["P.y"][0] + 100) / 2;
  const synth::FourBarClosedForm cf(721, 2 * M_PI, 1.0);
  Eigen::MatrixXd E;
  const std::array<double, 6> p{0, 100, Bx, By, 200, 0};
  cf.trajectory(p, E);
  double err = 0.0;
  for (Eigen::Index k = 0; k < 721; ++k) {
    const double th = M_PI / 2 + 2 * M_PI * cf.times()[static_cast<size_t>(k)];
    const double Ax = 100 * std::cos(th), Ay = 100 * std::sin(th);
    err = std::max({err, std::abs(c["P.x"][static_cast<size_t>(k)] - (4 * E(k, 0) - 3 * Ax)),
                    std::abs(c["P.y"][static_cast<size_t>(k)] - (4 * E(k, 1) - 3 * Ay))});
  }
  MESSAGE("lambda: max |P - closed form| = " << err << " mm");
  CHECK(err < 1e-6);
}

TEST_CASE("examples: six-bars and Jansen's leg close their paths after a full crank turn") {
  for (const char* name : {"watt_sixbar", "stephenson_sixbar", "jansen_leg"}) {
    simulateExample(name);
    const Csv c = readCsv(scratch() / (std::string(name) + ".csv"));
    double gap = 0.0, span = 0.0;
    for (const auto& [col, v] : c.col) {
      if (col.size() < 3 || (col.compare(col.size() - 2, 2, ".x") != 0 && col.compare(col.size() - 2, 2, ".y") != 0))
        continue;
      gap = std::max(gap, std::abs(v.back() - v.front()));
      span = std::max(span, *std::max_element(v.begin(), v.end()) - *std::min_element(v.begin(), v.end()));
    }
    MESSAGE(std::string(name) << ": path closes within " << gap << " mm (it spans " << span << " mm)");
    CHECK(gap < 1e-6);
    CHECK(span > 10.0);
  }
}

TEST_CASE("simulate: bad input exits 2 with file:line:col, a singular mechanism exits 3 with time and angle") {
  const fs::path bad = scratch() / "bad.linkage";
  std::ofstream(bad) << "param x = 1 in [0, 2]\npoint A = (x, y)\n";
  Run r = runCli("simulate " + bad.string());
  CHECK(r.code == 2);
  CHECK(r.err.find(bad.string() + ":2:15: unknown name 'y'") != std::string::npos);
  r = runCli("simulate " + kExamples + "fourbar_paper.linkage --set xa=3");
  CHECK(r.code == 2);
  CHECK(r.err.find("did you mean 'xA'?") != std::string::npos);
  r = runCli("simulate " + kExamples + "fourbar_paper.linkage --set xA=500");
  CHECK(r.code == 2);
  CHECK(r.err.find("outside the range") != std::string::npos);
  r = runCli("simulate /nonexistent.linkage");
  CHECK(r.code == 2);
  // the centre of the Table-1 box locks up before 30 degrees
  const fs::path csv = scratch() / "singular.csv";
  r = runCli("simulate " + kExamples + "fourbar_paper.linkage --set xB=270 --set xO2=270 --csv " + csv.string());
  CHECK(r.code == 3);
  CHECK(r.err.find("numerical failure at t = ") != std::string::npos);
  CHECK(r.err.find("driver angle") != std::string::npos);
  CHECK(r.err.find("singular configuration") != std::string::npos);
  const Csv c = readCsv(csv);  // what was computed before the dead centre is kept
  CHECK(c["t"].size() > 100);
  CHECK(c["t"].size() < 500);
  CHECK(runCli("simulate --help").code == 0);
}

TEST_CASE("simulate: every malformed file exits 2 with its file:line:col message") {
  const auto cases = testing::malformedLinkages();
  for (size_t k = 0; k < cases.size(); ++k) {
    const fs::path f = scratch() / "f.linkage";
    std::ofstream(f, std::ios::binary) << cases[k].text;
    const Run r = runCli("simulate " + f.string());
    CHECK_MESSAGE(r.code == 2, "case " << k << ": exit " << r.code << ", " << r.err);
    const std::string where = f.string() + cases[k].where.substr(std::string("f.linkage").size());
    CHECK_MESSAGE(r.err.find(where) != std::string::npos, "case " << k << ": " << r.err);
    CHECK_MESSAGE(r.err.find(cases[k].what) != std::string::npos, "case " << k << ": " << r.err);
  }
}

TEST_CASE("simulate --json: a gear pair's torque balances the load it carries, the driver's the power") {
  // two gears on ground pivots, the first driven at constant speed (no inertia torques), a
  // constant torque T on the second: the pair turns the second with -T, and the driver
  // supplies -R T (the power T omega_b = T R omega_a comes through the mesh)
  const fs::path file = scratch() / "gear_torque.linkage";
  std::ofstream(file) << "units length mm  angle deg  time s  mass kg\n"
                         "point O1 = (0, 0)\npoint A = (20, 0)\npoint O2 = (50, 0)\npoint B = (80, 0)\n"
                         "body first O1 A mass 1 inertia 300\nbody second O2 B mass 1 inertia 700\n"
                         "revolute O1 ground first\nrevolute O2 ground second\n"
                         "gear mesh first second ratio -1.5\ntorque load second 250\n"
                         "drive first angle = 90 * t\nsimulate t = 0 .. 1 samples 5\noutput A B\n";
  const fs::path json = scratch() / "gear_torque.json";
  const Run r = runCli("simulate " + file.string() + " --json " + json.string());
  REQUIRE_MESSAGE(r.code == 0, r.err);
  const nlohmann::json j = readJson(json);
  REQUIRE(j.contains("gear_torques"));
  CHECK(j["gear_torques"]["mesh"]["on"] == "second");
  const auto gear = j["gear_torques"]["mesh"]["torque"].get<std::vector<double>>();
  const auto drive = j["driver_torques"]["first"].get<std::vector<double>>();
  REQUIRE(gear.size() == 5);
  REQUIRE(drive.size() == 5);
  for (size_t k = 0; k < gear.size(); ++k) {
    CHECK(std::abs(gear[k] + 250.0) < 1e-9 * 250.0);
    CHECK(std::abs(drive[k] - 1.5 * 250.0) < 1e-9 * 375.0);
  }
}

TEST_CASE("simulate: --rtol alone, --rtol with --atol and the help text agree") {
  const multibody::Model m = multibody::loadLinkage(kExamples + "fourbar_paper.linkage");
  auto tolerances = [&](const std::string& args) {
    const fs::path json = scratch() / "tol.json";
    const Run r = runCli("simulate " + kExamples + "fourbar_paper.linkage " + args + " --json " + json.string());
    REQUIRE_MESSAGE(r.code == 0, r.err);
    std::ifstream in(json);
    const auto j = nlohmann::json::parse(in);
    return std::array<double, 3>{j["run"]["rtol"].get<double>(), j["run"]["atol_length"].get<double>(),
                                 j["run"]["atol_angle"].get<double>()};
  };
  const auto alone = tolerances("--rtol 1e-10");
  CHECK(alone[0] == 1e-10);
  CHECK(alone[1] == doctest::Approx(1e-10 * m.lengthScale()));  // "default: --rtol times the model's size"
  CHECK(alone[2] == doctest::Approx(1e-10));
  const auto both = tolerances("--rtol 1e-10 --atol 1e-9");
  CHECK(both[1] == 1e-9);
  CHECK(both[2] == doctest::Approx(1e-9 / m.lengthScale()));
  const auto none = tolerances("");
  CHECK(none[0] == multibody::SimulatorOptions::defaultTolerance(multibody::Analysis::Kinematic));
  CHECK(none[1] == doctest::Approx(none[0] * m.lengthScale()));
  REQUIRE(runCli("simulate --help").code == 0);
  std::ifstream help(scratch() / "stdout.txt");
  std::stringstream hs;
  hs << help.rdbuf();
  CHECK(hs.str().find("default: --rtol times the model's size") != std::string::npos);
  CHECK(hs.str().find("default: 4e-9 for kinematic, 1e-9 for dynamic analysis") != std::string::npos);
}

TEST_CASE("simulate --set with NaN, infinite or overflowing values is exit 2 naming the value") {
  for (const char* v : {"nan", "NaN", "inf", "-inf", "1e400", ""}) {
    const Run r = runCli("simulate " + kExamples + "fourbar_paper.linkage --set xA=" + v);
    INFO(v << ": " << r.err);
    CHECK(r.code == 2);
    CHECK(r.err.find("--set xA=") != std::string::npos);
  }
}

TEST_CASE("simulate --check-derivatives passes a correct model at the defaults and prints its bound") {
  for (const char* name : {"pendulum", "fourbar_paper"}) {
    const Run r = runCli("simulate " + kExamples + name + ".linkage --check-derivatives");
    CHECK_MESSAGE(r.code == 0, name << ": " << r.err);
    std::ifstream out(scratch() / "stdout.txt");
    std::stringstream os;
    os << out.rdbuf();
    CHECK(os.str().find("derivative check (runs at rtol") != std::string::npos);
    CHECK(os.str().find("bound") != std::string::npos);
    CHECK(os.str().find("passed") != std::string::npos);
  }
}

TEST_CASE("simulate --csv/--json/--svg into a device node, a FIFO or a symlink writes through and replaces none") {
  const fs::path d = scratch() / "special";
  fs::remove_all(d);
  fs::create_directories(d);
  const fs::path null = d / "null";  // a device node of our own (/dev/null's numbers), never the system's
  const bool haveDevice = ::mknod(null.c_str(), S_IFCHR | 0600, makedev(1, 3)) == 0;
  const fs::path real = d / "real.csv", link = d / "link.csv";
  fs::create_symlink("real.csv", link);
  const std::string svg = haveDevice ? null.string() : (d / "x.svg").string();
  const Run r = runCli("simulate " + kExamples + "fourbar_paper.linkage --csv " + link.string() + " --svg " + svg +
                       " --json " + svg);
  CHECK_MESSAGE(r.code == 0, r.err);
  CHECK(fs::is_symlink(fs::symlink_status(link)));
  CHECK(fs::file_size(real) > 10000);
  if (haveDevice) CHECK(fs::is_character_file(fs::status(null)));
  const Run toDir = runCli("simulate " + kExamples + "fourbar_paper.linkage --csv " + d.string());
  CHECK(toDir.code == 2);  // a directory as the output: the user's to fix, nothing replaced
  CHECK(toDir.err.find("directory") != std::string::npos);
  CHECK(fs::is_directory(d));
}
