// `mechsynth synth` end to end: every method on a target made from a known
// set of the reference four-bar, the files it writes (linkage, SVG, JSON) and
// its exit codes; malformed targets are exit 2 naming the problem.
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "cli_runs.hpp"
#include "scratch_folder.hpp"

namespace fs = std::filesystem;
using namespace mechsynth;

namespace {

using testing::kBin;
const std::string kModel = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/fourbar_paper.linkage";
const std::string kNet = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/networks/lambda0.3.msnet";

fs::path dir() {
  return mechsynth::testing::scratchFolder("mechsynth_synth_cli");
}

using Run = testing::CliRun;
using testing::slurp;

Run synth(const std::string& args) { return testing::runMechsynth("synth " + kModel + " " + args, dir()); }

// The dense target of a set off the grid, and its parameters.
const std::vector<double> kTruth{62.5, 113.0, 271.0, 126.0, 214.0, 37.0};
fs::path denseTarget() {
  const fs::path p = dir() / "target.csv";
  if (fs::exists(p)) return p;
  const multibody::Model m = multibody::loadLinkage(kModel);
  const auto r = multibody::Simulator(m, {}).run(kTruth);
  REQUIRE(r.summary.ok());
  std::ofstream f(p);
  f.precision(17);
  f << "t,x,y\n";
  for (Eigen::Index k = 0; k < r.points.rows(); ++k) f << r.t(k) << ',' << r.points(k, 0) << ',' << r.points(k, 1) << '\n';
  return p;
}

fs::path file(const std::string& name, const std::string& text) {
  const fs::path p = dir() / name;
  std::ofstream(p) << text;
  return p;
}

}  // namespace

TEST_CASE("synth: every method writes the mechanism, the overlay and the summary, exit 0") {
  const fs::path target = denseTarget();
  struct Case {
    const char* method;
    const char* extra;
    double rmse;  // mm the method must reach here
  };
  for (const Case c : {Case{"local", "", 1e-4}, Case{"derivative-free", "", 0.5}, Case{"global", "", 1e-4},
                       Case{"surrogate", " --surrogate NET", 5.0}, Case{"hybrid", " --surrogate NET", 1e-4}}) {
    std::string extra = c.extra;
    if (const auto at = extra.find("NET"); at != std::string::npos) extra.replace(at, 3, kNet);
    const fs::path fit = dir() / (std::string(c.method) + ".linkage"), svg = dir() / (std::string(c.method) + ".svg"),
                   json = dir() / (std::string(c.method) + ".json");
    const Run r = synth("--target " + target.string() + " --method " + c.method + extra + " --out " + fit.string() +
                        " --svg " + svg.string() + " --json " + json.string());
    INFO(c.method << ": " << r.out << r.err);
    REQUIRE(r.code == 0);
    const auto j = nlohmann::json::parse(slurp(json));
    for (const char* key : {"method", "parameters", "rmse_mm", "objective", "simulator_calls", "wall_s", "termination"})
      CHECK_MESSAGE(j.contains(key), key);
    CHECK(j["rmse_mm"].get<double>() < c.rmse);
    CHECK(std::isfinite(j["objective"].get<double>()));
    // the written mechanism is a linkage file that reproduces the found parameters
    const multibody::Model found = multibody::loadLinkage(fit.string());
    for (int k = 0; k < found.np(); ++k) {
      const auto& par = found.parameters()[static_cast<size_t>(k)];
      CHECK(par.nominal == doctest::Approx(j["parameters"][par.name].get<double>()).epsilon(1e-12));
    }
    const std::string s = slurp(svg);
    CHECK(s.rfind("<svg", 0) == 0);
    CHECK(s.find("</svg>") != std::string::npos);
  }
}

TEST_CASE("synth: malformed targets and options are exit 2 with the problem named") {
  const fs::path good = denseTarget();
  struct Bad {
    const char* name;
    std::string text;
    const char* says;
  };
  const Bad bad[] = {
      {"missing_column.csv", "t,x\n0,1\n0.5,2\n", "y"},
      {"nan.csv", "t,x,y\n0,70,120\n0.5,nan,121\n1,72,122\n", "nan"},
      {"empty.csv", "", "empty"},
      {"header_only.csv", "t,x,y\n", "no"},
      {"outside_span.csv", "t,x,y\n0,70,120\n5,71,121\n", "span"},
      {"not_a_number.csv", "t,x,y\n0,70,120\n0.5,seventy,121\n", "number"},
  };
  for (const auto& b : bad) {
    const fs::path p = file(b.name, b.text);
    const Run r = synth("--target " + p.string() + " --method local");
    INFO(b.name << ": " << r.err);
    CHECK(r.code == 2);
    CHECK(r.err.find(b.name) != std::string::npos);  // the file is named
    std::string lower = r.err;
    for (auto& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    CHECK(lower.find(b.says) != std::string::npos);
  }
  CHECK(synth("--target " + (dir() / "no_such_file.csv").string() + " --method local").code == 2);
  const Run dirTarget = synth("--target " + dir().string() + " --method local");
  CHECK(dirTarget.code == 2);
  CHECK(dirTarget.err.find("is a directory") != std::string::npos);
  const Run dirNet = synth("--target " + good.string() + " --method hybrid --surrogate " + dir().string());
  CHECK(dirNet.code == 2);
  CHECK(dirNet.err.find(dir().string() + ": is a directory") != std::string::npos);
  CHECK(synth("--target " + good.string() + " --method sideways").code == 2);
  CHECK(synth("--target " + good.string() + " --method surrogate").code == 2);  // needs --surrogate
  CHECK(synth("--target " + good.string() + " --method local --vars xA,nope").code == 2);
  CHECK(synth("--target " + good.string() + " --method local --bound xA=5:1").code == 2);
  CHECK(synth("--target " + good.string() + " --method hybrid --surrogate " + file("bad.msnet", "MSNET junk").string())
            .code == 2);
}

TEST_CASE("synth: what a user meets is answered, each with its exit code and message") {
  const fs::path good = denseTarget();
  const std::string t = "--target " + good.string();
  const Run typo = synth(t + " --method local --vars xa");
  CHECK(typo.code == 2);
  CHECK(typo.err.find("--vars: the model has no parameter 'xa'; did you mean 'xA'?") != std::string::npos);
  const Run start = synth(t + " --method local --vars xA --start xA=500");
  CHECK(start.code == 2);
  CHECK(start.err.find("--start xA=500: outside the bounds [0, 140] of 'xA'") != std::string::npos);
  const Run hybrid = synth(t + " --method hybrid");
  CHECK(hybrid.code == 2);
  CHECK(hybrid.err.find("the global and local methods need neither") != std::string::npos);
  // the truth's xA is 62.5: bounded to [70, 80], the fit ends on 70, legal and warned
  const fs::path fitted = dir() / "on_bound.linkage";
  const Run onBound = synth(t + " --method local --vars xA --bound xA=70:80 --out " + fitted.string());
  INFO(onBound.out << onBound.err);
  CHECK(onBound.code == 0);
  CHECK(onBound.out.find("warning: xA = 70 ends on its lower bound of [70, 80]") != std::string::npos);
  // the written design is the user's file: its comments and expressions kept, the value moved
  const std::string written = slurp(fitted);
  CHECK(written.find("point E  = (A + B) / 2          # coupler midpoint") != std::string::npos);
  CHECK(written.find("param xA  = 70") != std::string::npos);
  CHECK(written.find("in [0, 140]   step 10") != std::string::npos);
  // a timed target, no network, no method: the global search, said; "time" names the time column
  std::ifstream in(good);
  std::string header, rows, sparse;  // all 500 rows, and every 50th
  std::getline(in, header);
  for (std::string line; std::getline(in, line);) {
    if (std::count(rows.begin(), rows.end(), '\n') % 50 == 0) sparse += line + "\n";
    rows += line + "\n";
  }
  const fs::path spelled = file("spelled.csv", "time,X,Y\n" + rows);
  const Run chosen = synth("--target " + spelled.string() + " --vars xA --json " + (dir() / "chosen.json").string());
  INFO(chosen.out << chosen.err);
  CHECK(chosen.code == 0);
  CHECK(chosen.err.find("note: no network (--network) or path index (--index): the global search") != std::string::npos);
  const auto j = nlohmann::json::parse(slurp(dir() / "chosen.json"));
  CHECK(j["method"] == "global");
  CHECK_FALSE(j.contains("instants_s"));  // timed: no instants to find
  CHECK(j["rmse_mm"].get<double>() > 1.0);  // only xA moves; the rest stays at the nominal
  // a time column under another name: a path, and the note says why
  const fs::path renamed = file("renamed.csv", "seconds,x,y\n" + sparse);
  const Run path = synth("--target " + renamed.string() + " --vars xA --method local");
  CHECK(path.err.find("has no column t (or time), so its points are a path whose timing is free; its other columns "
                      "are ignored: 'seconds'") != std::string::npos);
}

// The whole pipeline on a slider-crank: the shipped network of the offset
// slider-crank (examples/networks/README.md says how `dataset` and `train`
// made it; its output is the slider's pin B) and `compare MODEL`: the
// hybrid (network estimate, then Levenberg-Marquardt on the exact Jacobian)
// reaches the exact mechanism, RMSE <= 1e-6 mm, on every one of 100 cases.
TEST_CASE("compare on the offset slider-crank: hybrid exact (<= 1e-6 mm) on 100 % of 100 cases") {
  const std::string model = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/slider_crank_offset.linkage";
  const std::string net = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/networks/slider_crank_offset.msnet";
  const fs::path out = dir() / "slider_compare";
  const std::string cmd = kBin + " compare " + model + " --network " + net +
                          " --methods surrogate hybrid --cases 100 --seed 7 --overlays 0 --no-progress --out " +
                          out.string() + " >" + (dir() / "cmp.txt").string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  INFO(slurp(dir() / "cmp.txt"));
  REQUIRE((WIFEXITED(status) && WEXITSTATUS(status) == 0));
  const auto report = nlohmann::json::parse(slurp(out / "report.json"));
  CHECK(report.at("cases") == 100);
  const auto& hybrid = report.at("methods").at("hybrid slider_crank_offset");
  MESSAGE("hybrid: RMSE median " << hybrid.at("rmse_median_mm") << " mm, max " << hybrid.at("rmse_max_mm")
                                 << " mm, " << hybrid.at("simulator_calls_median") << " simulator calls (median)");
  CHECK(hybrid.at("rmse_max_mm").get<double>() <= 1e-6);
  CHECK(hybrid.at("share_singular").get<double>() == 0.0);
  const auto& surrogate = report.at("methods").at("surrogate slider_crank_offset");
  CHECK(surrogate.at("rmse_median_mm").get<double>() < 1.0);  // 0.28 mm when shipped
}

// compare --timing free: untimed cases (points at random instants of a
// random valid mechanism) reach every non-network method; the report says
// the timing, the points per case and each case's size, and the share of
// cases within 1e-6 of it.
TEST_CASE("compare --timing free: untimed cases of the nine-variable four-bar, the report's fields") {
  const std::string model = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/classical/fourbar9.linkage";
  const fs::path out = dir() / "free_compare";
  const std::string cmd = kBin + " compare " + model + " --timing free --points 6 --methods local " +
                          "--cases 3 --seed 4 --overlays 1 --no-progress --out " + out.string() + " >" +
                          (dir() / "free.txt").string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  INFO(slurp(dir() / "free.txt"));
  REQUIRE((WIFEXITED(status) && WEXITSTATUS(status) == 0));
  const auto report = nlohmann::json::parse(slurp(out / "report.json"));
  CHECK(report.at("timing") == "free");
  CHECK(report.at("points") == 6);
  REQUIRE(report.at("per_case").size() == 3);
  for (const auto& c : report.at("per_case")) CHECK(c.at("size_mm").get<double>() > 0.1);
  const double share = report.at("methods").at("local").at("share_under_1e-6_of_size");
  CHECK((share >= 0.0 && share <= 1.0));
  CHECK(fs::exists(out / "case_0.svg"));
  // no network given: surrogate alone is no method
  const int none = std::system((kBin + " compare " + model + " --timing free --methods surrogate --cases 1 " +
                                "--no-progress --out " + (dir() / "free_none").string() + " >/dev/null 2>&1").c_str());
  CHECK((WIFEXITED(none) && WEXITSTATUS(none) == 2));
  // the old spelling --model still reads the model, and says the new one
  const std::string old = kBin + " compare --model " + model + " --timing free --methods surrogate --cases 1 " +
                          "--no-progress --out " + (dir() / "free_old").string() + " 2>&1";
  const std::string said = [&] {
    std::string text;
    if (FILE* f = popen(old.c_str(), "r")) {
      char buf[512];
      while (fgets(buf, sizeof buf, f)) text += buf;
      pclose(f);
    }
    return text;
  }();
  CHECK(said.find("note: --model is now the positional MODEL") != std::string::npos);
}

// A path without timing: synth's default method is then the global search
// (no network reads paths yet); its report gives the SSE, the instants and
// the defects. Case B of the classical benchmark, one command.
TEST_CASE("synth on a path without timing: global by default, case B solved, defects printed" * doctest::test_suite("slow")) {
  const std::string dir9 = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/classical/";
  const std::string cmd = kBin + " synth " + dir9 + "fourbar9_circuit2.linkage --target " + dir9 +
                          "case_b.csv --require grashof-crank >" + (dir() / "path.txt").string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  const std::string out = slurp(dir() / "path.txt");
  INFO(out);
  REQUIRE((WIFEXITED(status) && WEXITSTATUS(status) == 0));
  CHECK(out.rfind("note: no network (--network) or path index (--index): the global search (--method global)\n"
                  "global (screened multistart + LM): RMSE ", 0) == 0);
  const auto at = out.find("SSE ");
  REQUIRE(at != std::string::npos);
  CHECK(std::stod(out.substr(at + 4)) <= 1e-10);
  CHECK(out.find("instants [s]:") != std::string::npos);
  CHECK(out.find("defects: order kept, one circuit, crank-rocker") != std::string::npos);
}

// A path network (`mechsynth train-paths`): synth's default on a path given
// one is the hybrid; a trajectory network on a path, and a path network on a
// timed target, are exit 2 saying which network the target needs.
TEST_CASE("synth on a path with the shipped path network: hybrid by default and exact, the wrong kind of network refused") {
  const std::string ex = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/";
  const multibody::Model m = multibody::loadLinkage(ex + "classical/fourbar9.linkage");
  // 12 points of a crank-rocker's coupler curve, every 30 degrees of the crank from 10
  const std::vector<double> p{38.0, 11.0, 41.0, 33.0, 24.0, -9.0, 1.1, -12.0, 17.0};
  multibody::SimulatorOptions so;
  for (int k = 0; k <= 12; ++k) so.times.push_back(k == 0 ? 0.0 : (10.0 + 30.0 * (k - 1)) / 360.0);
  const auto r = multibody::Simulator(m, so).run(p);
  REQUIRE(r.summary.ok());
  std::ostringstream csv;
  csv.precision(17);
  csv << "x,y\n";
  for (Eigen::Index k = 1; k < r.points.rows(); ++k) csv << r.points(k, 0) << ',' << r.points(k, 1) << '\n';
  const fs::path target = file("path12.csv", csv.str());
  const std::string net = ex + "networks/fourbar9_paths.msnet";
  auto run = [&](const std::string& model, const std::string& args) {
    const std::string cmd = kBin + " synth " + model + " " + args + " >" + (dir() / "pn.txt").string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    return Run{WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir() / "pn.txt"), ""};
  };
  const Run ok = run(ex + "classical/fourbar9.linkage", "--target " + target.string() + " --network " + net);
  INFO(ok.out);
  REQUIRE(ok.code == 0);
  CHECK(ok.out.rfind("hybrid (path network + LM): RMSE ", 0) == 0);
  CHECK(std::stod(ok.out.substr(ok.out.find("RMSE ") + 5)) <= 1e-6);
  const Run timedNet = run(kModel, "--target " + target.string() + " --surrogate " + kNet);  // the old spelling
  CHECK(timedNet.code == 2);
  CHECK(timedNet.out.rfind("note: --surrogate is now --network; the old spelling goes in the next release\n", 0) == 0);
  CHECK(timedNet.out.find("needs a path network") != std::string::npos);
  const Run pathNet = run(ex + "classical/fourbar9.linkage", "--target " + denseTarget().string() + " --surrogate " + net);
  CHECK(pathNet.code == 2);
  CHECK(pathNet.out.find("reads paths without timing") != std::string::npos);
}

TEST_CASE("cognates and synth --cognates write two checked linkage files, --require and the JSON's defects") {
  const fs::path out = dir() / "cognates";
  const std::string cmd = kBin + " cognates " + kModel + " --set xA=40 --out " + out.string() + " >" +
                          (dir() / "cog.txt").string() + " 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const std::string said = slurp(dir() / "cog.txt");
  CHECK(said.find("keeps the timing") != std::string::npos);
  for (const char* name : {"cognate_left.linkage", "cognate_right.linkage"}) {
    CAPTURE(name);
    const multibody::Model c = multibody::loadLinkage((out / name).string());
    const multibody::Model m = multibody::loadLinkage(kModel);
    std::vector<double> p = m.nominal();
    p[0] = 40;  // xA
    CHECK(c.nominal() == p);  // the original's parameters, at the values set
    const auto a = multibody::Simulator(m, {}).run(p), b = multibody::Simulator(c, {}).run(p);
    REQUIRE(b.summary.ok());
    CHECK((a.points.leftCols(2) - b.points.leftCols(2)).rowwise().norm().maxCoeff() <= 1e-6);
  }
  // a model without cognates: exit 2 saying why
  const std::string bad = kBin + " cognates " + std::string(MECHSYNTH_SOURCE_DIR) + "/examples/watt_sixbar.linkage --out " +
                          (dir() / "none").string() + " >" + (dir() / "bad.txt").string() + " 2>&1";
  const int status = std::system(bad.c_str());
  CHECK(WEXITSTATUS(status) == 2);
  CHECK(slurp(dir() / "bad.txt").find("four-bar") != std::string::npos);
  // synth: the result's cognates, the requirements, the defects in the JSON
  const Run r = synth("--target " + denseTarget().string() + " --method hybrid --surrogate " + kNet +
                      " --require min-transmission=5 --cognates " + (dir() / "fit-cognates").string() + " --json " +
                      (dir() / "fit.json").string());
  CHECK(r.code == 0);
  CHECK(fs::exists(dir() / "fit-cognates" / "cognate_right.linkage"));
  const auto j = nlohmann::json::parse(slurp(dir() / "fit.json"));
  CHECK(j["defects"]["min_transmission_deg"].get<double>() >= 5.0);
  CHECK(j["defects"].contains("grashof_margin"));
  CHECK(j["stop"].get<std::string>() == "target reached");
  for (const char* wrong : {"min-transmission", "min-transmission=x", "grashof-margin=", "stiff"}) {
    CAPTURE(wrong);
    const Run w = synth("--target " + denseTarget().string() + " --method local --require " + wrong);
    CHECK(w.code == 2);
    CHECK(w.err.find("--require") != std::string::npos);
  }
}

// The path index through the command line: index-paths writes it, compare
// reports it beside a method and the shapes' Chamfer distances, synth
// refuses a foreign or timed use with exit 2 naming the problem.
TEST_CASE("index-paths, compare --index and synth --index: the report's fields and the refusals") {
  const std::string model = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/classical/fourbar9.linkage";
  const fs::path idx = dir() / "fb9.msidx";
  auto run = [&](const std::string& args) {
    const int status = std::system((kBin + " " + args + " >" + (dir() / "idx.txt").string() + " 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  REQUIRE(run("index-paths " + model + " --designs 200 --seed 2 --no-progress --out " + idx.string()) == 0);
  CHECK(slurp(dir() / "idx.txt").find("200 designs (seed 2)") != std::string::npos);
  const fs::path out = dir() / "idx_compare";
  REQUIRE(run("compare " + model + " --timing free --index " + idx.string() +
              " --methods surrogate --cases 3 --seed 4 --overlays 0 --no-progress --out " + out.string()) == 0);
  const auto report = nlohmann::json::parse(slurp(out / "report.json"));
  const auto& m = report.at("methods").at("surrogate fb9");
  CHECK(m.at("chamfer_median").get<double>() > 0.0);
  CHECK(m.at("chamfer_median").get<double>() < 2.0);
  const double complete = m.at("share_of_candidates_complete");
  CHECK((complete > 0.0 && complete <= 1.0));
  for (const auto& c : report.at("per_case")) {
    CHECK(c.at("results").at("surrogate fb9").contains("chamfer"));
    CHECK(c.at("results").at("surrogate fb9").at("candidates").at(0) == 16);  // --candidates' default
  }
  // an index of the path model read for a timed target, for another model, and a file that is none
  CHECK(run("synth " + kModel + " --target " + denseTarget().string() + " --index " + idx.string()) == 2);
  CHECK(slurp(dir() / "idx.txt").find("another model") != std::string::npos);
  const fs::path bad = file("bad.msidx", "not an index\n");
  CHECK(run("synth " + model + " --target " + file("p.csv", "x,y\n0,0\n1,0\n1,1\n0,1\n").string() + " --index " +
            bad.string()) == 2);
  CHECK(slurp(dir() / "idx.txt").find("not a mechsynth path index") != std::string::npos);
}

// Several answers from the command line: synth --solutions lists each
// solution's cognates (text and JSON) and --cognates writes every
// solution's; compare --solutions counts the distinct exact mechanisms per
// case and draws one case's. The path: ten points of a double-crank, whose
// three cognates are all crank-driven in the model's family.
TEST_CASE("synth and compare --solutions: each solution's cognates, the exact mechanisms counted and drawn" * doctest::test_suite("slow")) {
  const std::string ex = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/";
  const std::string model = ex + "classical/fourbar9.linkage", net = ex + "networks/fourbar9_paths_mixture8.msnet";
  const multibody::Model m = multibody::loadLinkage(model);
  multibody::SimulatorOptions so;
  for (const int k : {0, 3, 40, 75, 110, 150, 190, 230, 270, 300, 340}) so.times.push_back(k / 360.0);
  const auto r = multibody::Simulator(m, so).run(std::vector<double>{27.57, 38.16, 46.48, 53.81, 20.77, -16.65, 0.07, -42.84, -0.67});
  REQUIRE(r.summary.ok());
  std::ostringstream csv;
  csv.precision(17);
  csv << "x,y\n";
  for (Eigen::Index k = 1; k < r.points.rows(); ++k) csv << r.points(k, 0) << ',' << r.points(k, 1) << '\n';
  const fs::path target = file("double_crank.csv", csv.str()), cognates = dir() / "solution_cognates";
  fs::remove_all(cognates);
  const std::string cmd = kBin + " synth " + model + " --target " + target.string() + " --surrogate " + net +
                          " --solutions 3 --cognates " + cognates.string() + " --json " + (dir() / "sol.json").string() +
                          " >" + (dir() / "sol.txt").string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  const std::string out = slurp(dir() / "sol.txt");
  INFO(out);
  REQUIRE((WIFEXITED(status) && WEXITSTATUS(status) == 0));
  CHECK(out.find("its cognates: left (fixed pivots") != std::string::npos);
  const auto j = nlohmann::json::parse(slurp(dir() / "sol.json"));
  REQUIRE(j.at("solutions").size() == 3);
  for (const auto& s : j.at("solutions")) {
    REQUIRE(s.at("cognates").size() == 2);
    CHECK(s.at("cognates")[1].at("timed") == true);
    CHECK(s.at("cognates")[0].at("fixed_pivots").size() == 2);
  }
  for (const char* f : {"cognate_left.linkage", "solution_2/cognate_left.linkage", "solution_3/cognate_right.linkage"})
    CHECK(fs::exists(cognates / f));

  const fs::path report = dir() / "solutions_compare";
  const std::string cmp = kBin + " compare " + model + " --timing free --network " + net +
                          " --methods hybrid --solutions 3 --cases 2 --seed 1 --overlays 0 --no-progress --out " +
                          report.string() + " >" + (dir() / "cmp.txt").string() + " 2>&1";
  const int cs = std::system(cmp.c_str());
  INFO(slurp(dir() / "cmp.txt"));
  REQUIRE((WIFEXITED(cs) && WEXITSTATUS(cs) == 0));
  const auto rep = nlohmann::json::parse(slurp(report / "report.json"));
  const auto& h = rep.at("methods").at("hybrid fourbar9_paths_mixture8");
  CHECK(h.at("share_with_two_or_more_exact").get<double>() == doctest::Approx(0.5));  // case 1: two of a cognate triple
  CHECK(h.at("exact_with_cognates_median").get<double>() == doctest::Approx(3));
  CHECK(rep.at("per_case")[1].at("results").at("hybrid fourbar9_paths_mixture8").at("exact_mechanisms")[0] == 2);
  CHECK(fs::exists(report / "solutions_case_1.svg"));
  CHECK(slurp(report / "report.md").find("solutions_case_1.svg") != std::string::npos);
}

// A dataset folder as the timed cases' nearest-neighbour inverse: compare
// --nearest reports its surrogate and hybrid beside the other methods, and
// refuses it for untimed cases and for another linkage file's folder.
TEST_CASE("compare --nearest: a dataset's nearest sets as a timed inverse, and the refusals") {
  const fs::path data = dir() / "nearest_sets", out = dir() / "nearest_compare";
  fs::remove_all(data);
  auto run = [&](const std::string& args) {
    const int status = std::system((kBin + " " + args + " >" + (dir() / "nearest.txt").string() + " 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  REQUIRE(run("dataset " + kModel + " --random 600 --seed 3 --no-progress --out " + data.string()) == 0);
  const int code = run("compare " + kModel + " --nearest " + data.string() +
                       " --methods surrogate,hybrid --cases 3 --seed 2 --overlays 0 --no-progress --out " + out.string());
  INFO(slurp(dir() / "nearest.txt"));
  REQUIRE(code == 0);
  const auto rep = nlohmann::json::parse(slurp(out / "report.json"));
  const auto& s = rep.at("methods").at("surrogate nearest nearest_sets");
  const auto& h = rep.at("methods").at("hybrid nearest nearest_sets");
  CHECK(s.at("rmse_median_mm").get<double>() > 1e-3);  // a set of the index, not the truth
  CHECK(h.at("share_under_1e-6_of_size").get<double>() == doctest::Approx(1.0));
  CHECK(run("compare " + kModel + " --nearest " + data.string() + " --timing free --methods surrogate --cases 1 "
            "--no-progress --out " + out.string()) == 2);
  CHECK(slurp(dir() / "nearest.txt").find("--nearest serves timed cases") != std::string::npos);
  const std::string other = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/classical/fourbar9.linkage";
  CHECK(run("compare " + other + " --nearest " + data.string() + " --methods surrogate --cases 1 --no-progress "
            "--out " + out.string()) == 2);
  CHECK(slurp(dir() / "nearest.txt").find("made from another linkage file") != std::string::npos);
}
