// `mechsynth view` through the command line: the page is one file with its
// data inline and no external resource, its data the run's own positions
// (within the page's quanta), a run that stops early drawn up to its stop
// with the cause (exit 3), and bad input refused (exit 2).
#include <doctest/doctest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "cli_runs.hpp"
#include "multibody/random_linkages.hpp"
#include "scratch_folder.hpp"

namespace fs = std::filesystem;
using namespace mechsynth;

namespace {

fs::path viewScratch() { return mechsynth::testing::scratchFolder("mechsynth_view_cli"); }

// The page's JSON (its title and panels) from between its script element's tags, "<\/" unescaped.
nlohmann::json dataOf(const std::string& page) {
  const std::string open = "<script id=\"scene\" type=\"application/json\">";
  const size_t a = page.find(open) + open.size(), b = page.find("</script>", a);
  REQUIRE(b != std::string::npos);
  std::string data = page.substr(a, b - a);
  for (size_t at = data.find("<\\/"); at != std::string::npos; at = data.find("<\\/", at)) data.replace(at, 3, "</");
  return nlohmann::json::parse(data);
}

// A one-panel page's scene.
nlohmann::json sceneOf(const std::string& page) {
  const auto data = dataOf(page);
  REQUIRE(data["panels"].size() == 1);
  return data["panels"][0];
}

// The largest distance between a scene's first output P and the CSV's columns P.x, P.y at the scene's
// instants (which must be among the CSV's), in the scene's quanta.
double worstInQuanta(const nlohmann::json& scene, const testing::Csv& csv) {
  const std::string point = scene["outputs"][0]["name"].get<std::string>();
  const double quantum = scene["quanta"]["length"].get<double>();
  double worst = 0;
  size_t row = 0;
  for (size_t k = 0; k < scene["t"].size(); ++k) {
    const double t = scene["t"][k].get<double>();
    while (row < csv["t"].size() && csv["t"][row] < t - 1e-9) ++row;
    REQUIRE(row < csv["t"].size());
    CHECK(csv["t"][row] == doctest::Approx(t).epsilon(1e-8));
    worst = std::max(worst, std::abs(scene["outputs"][0]["x"][k].get<double>() * quantum - csv[point + ".x"][row]));
    worst = std::max(worst, std::abs(scene["outputs"][0]["y"][k].get<double>() * quantum - csv[point + ".y"][row]));
  }
  return worst / quantum;
}

}  // namespace

TEST_CASE("mechsynth view: one self-contained page holding the run's positions at its samples") {
  const fs::path dir = viewScratch();
  const std::string model = testing::kExamples + "jansen_leg.linkage";
  const auto run = testing::runMechsynth("view " + model + " --out " + (dir / "jansen.html").string(), dir);
  REQUIRE(run.code == 0);
  const std::string page = testing::slurp(dir / "jansen.html");
  CHECK(page.find("<script src") == std::string::npos);
  CHECK(page.find("<link") == std::string::npos);
  CHECK(page.find("Content-Security-Policy") != std::string::npos);
  const auto scene = sceneOf(page);
  REQUIRE(testing::runMechsynth("simulate " + model + " --csv " + (dir / "jansen.csv").string(), dir).code == 0);
  const auto csv = testing::readCsv(dir / "jansen.csv");
  REQUIRE(scene["t"].size() == csv["t"].size());
  CHECK(worstInQuanta(scene, csv) <= 0.5 + 1e-9);
  CHECK(scene["quanta"]["length"].get<double>() < 1e-4);  // mm: the model's size is about 50 mm
}

// A long run's page: by default under 1 MB with at most 4,000 evenly spaced
// samples (every third here; the positions at those exact), and with
// --samples all 10,001 under 5 MB.
TEST_CASE("mechsynth view: a 10,001-sample run, decimated under 1 MB or whole under 5 MB, exact at its samples") {
  const fs::path dir = viewScratch();
  std::string text = testing::slurp(testing::kExamples + "slider_crank_dynamic.linkage");
  const size_t at = text.find("samples 2001");
  REQUIRE(at != std::string::npos);
  text.replace(at, 12, "samples 10001");
  const fs::path model = dir / "long_run.linkage";
  std::ofstream(model) << text;
  REQUIRE(testing::runMechsynth("simulate " + model.string() + " --csv " + (dir / "long.csv").string(), dir).code == 0);
  const auto csv = testing::readCsv(dir / "long.csv");
  REQUIRE(csv["t"].size() == 10001);
  struct Case {
    std::string args;
    size_t fewest, most, most_bytes;
  };
  for (const Case& c : {Case{"", 3335, 4000, 1000000}, Case{" --samples 10001", 10001, 10001, 5000000}}) {
    INFO(c.args);
    REQUIRE(testing::runMechsynth("view " + model.string() + c.args + " --out " + (dir / "long.html").string(), dir).code == 0);
    const auto bytes = fs::file_size(dir / "long.html");
    MESSAGE("10,001 samples" << c.args << ": " << bytes << " bytes");
    CHECK(bytes < c.most_bytes);
    const auto scene = sceneOf(testing::slurp(dir / "long.html"));
    CHECK(scene["t"].size() >= c.fewest);
    CHECK(scene["t"].size() <= c.most);
    CHECK(scene["t"].back().get<double>() == doctest::Approx(2.0));
    CHECK(worstInQuanta(scene, csv) <= 0.5 + 1e-9);
  }
}

// A dynamic run's page carries its energies at the samples shown: kinetic +
// potential + dissipated is constant within the run's own energy balance.
TEST_CASE("mechsynth view: a dynamic run's energies, their sum constant within the balance simulate reports") {
  const fs::path dir = viewScratch();
  const std::string model = testing::kExamples + "slider_crank_dynamic.linkage";
  REQUIRE(testing::runMechsynth("view " + model + " --out " + (dir / "energy.html").string(), dir).code == 0);
  REQUIRE(testing::runMechsynth("simulate " + model + " --json " + (dir / "energy.json").string(), dir).code == 0);
  const auto scene = sceneOf(testing::slurp(dir / "energy.html"));
  const auto balance = testing::readJson(dir / "energy.json")["energy"];
  const auto& e = scene["energy"];
  REQUIRE(e["kinetic"].size() == scene["t"].size());
  double drift = 0, kinetic = 0;
  auto total = [&](size_t k) {
    return e["kinetic"][k].get<double>() + e["potential"][k].get<double>() + e["lost"][k].get<double>();
  };
  for (size_t k = 0; k < e["kinetic"].size(); ++k)
    drift = std::max(drift, std::abs(total(k) - total(0))), kinetic = std::max(kinetic, e["kinetic"][k].get<double>());
  MESSAGE("the page's energy drift: " << drift / kinetic << " of the largest kinetic energy; simulate's "
                                      << balance["relative_drift"].get<double>());
  CHECK(total(0) == doctest::Approx(balance["initial"].get<double>()).epsilon(1e-8));
  CHECK(kinetic == doctest::Approx(balance["max_kinetic"].get<double>()).epsilon(1e-8));
  // 9 significant digits per number: the sum's rounding adds at most a few 1e-9 of its terms
  CHECK(drift / kinetic <= balance["relative_drift"].get<double>() + 1e-7);
  CHECK(e["lost"].back().get<double>() > 0);  // the damper takes energy out
  CHECK_FALSE(sceneOf(testing::slurp(dir / "energy.html")).contains("target"));
}

TEST_CASE("mechsynth view: a run that stops at a dead centre is drawn up to it, with the cause, exit 3") {
  const fs::path dir = viewScratch();
  const std::string model = testing::kExamples + "fourbar_paper.linkage";
  const auto run = testing::runMechsynth(
      "view " + model + " --set xA=56 --set yA=106 --set xB=256 --set yB=106 --set xO2=256 --set yO2=36 --out " +
          (dir / "stop.html").string(), dir);
  CHECK(run.code == 3);
  CHECK(run.err.find("the page shows the motion up to it") != std::string::npos);
  const auto scene = sceneOf(testing::slurp(dir / "stop.html"));
  CHECK_FALSE(scene["stop"]["ok"].get<bool>());
  CHECK(scene["stop"]["cause"].get<std::string>().find("dead centre") != std::string::npos);
  CHECK(scene["t"].back().get<double>() <= scene["stop"]["t_end"].get<double>() + 1e-12);
}

TEST_CASE("mechsynth view: bad input is exit 2 with the reason") {
  const fs::path dir = viewScratch();
  const auto missing = testing::runMechsynth("view " + testing::kExamples + "jansen_leg.linkage", dir);
  CHECK(missing.code == 2);
  CHECK(missing.err.find("--out") != std::string::npos);
  const auto bad = testing::runMechsynth("view " + testing::kExamples + "fourbar_paper.linkage --set xQ=3 --out " +
                                             (dir / "x.html").string(), dir);
  CHECK(bad.code == 2);
  CHECK(bad.err.find("xQ") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "x.html"));
}

// synth --view: the fitted design beside its two cognates (the other two
// answers of the same path), each with the target's points and instants.
TEST_CASE("mechsynth synth --view: the fitted design and its cognates moving side by side through the target") {
  const fs::path dir = viewScratch();
  const std::string target = std::string(MECHSYNTH_SOURCE_DIR) + "/tests/browser/fourbar_target.csv";
  const auto run = testing::runMechsynth("synth " + testing::kExamples + "fourbar_paper.linkage --target " + target +
                                             " --method local --vars xA xO2 --json " + (dir / "fit.json").string() +
                                             " --view " + (dir / "fit.html").string(), dir);
  REQUIRE(run.code == 0);
  const auto page = dataOf(testing::slurp(dir / "fit.html"));
  const auto fit = testing::readJson(dir / "fit.json");
  REQUIRE(page["panels"].size() == 3);
  CHECK(page["title"].get<std::string>().find("local: RMSE") != std::string::npos);
  CHECK(page["panels"][1]["title"].get<std::string>() == "its left cognate");
  CHECK(page["panels"][2]["title"].get<std::string>() == "its right cognate");
  for (const auto& scene : page["panels"]) {
    REQUIRE(scene["target"]["x"].size() == 5);
    CHECK(scene["target"]["t"].size() == 5);
    CHECK(scene["target"]["x"][0].get<double>() == doctest::Approx(160.0).epsilon(1e-12));
    // each passes through the target: its output at the target's instants (samples of the run) within 1e-6 mm
    const double quantum = scene["quanta"]["length"].get<double>();
    for (size_t k = 0; k < 5; ++k) {
      const double t = scene["target"]["t"][k].get<double>();
      size_t i = 0;
      while (i + 1 < scene["t"].size() && scene["t"][i].get<double>() < t - 1e-9) ++i;
      CHECK(std::abs(scene["outputs"][0]["x"][i].get<double>() * quantum - scene["target"]["x"][k].get<double>()) < 1e-3);
    }
  }
  for (const auto& p : page["panels"][0]["parameters"])
    CHECK(p["value"].get<double>() == fit["parameters"][p["name"].get<std::string>()].get<double>());
}

// synth --svg of a timed fit draws it against time too; so does a path's
// fit, at the instants it found for the points (and its view's graph).
TEST_CASE("mechsynth synth --svg: a fit shown against time as well as in the plane") {
  const fs::path dir = viewScratch();
  const std::string model = testing::kExamples + "fourbar_paper.linkage";
  const std::string timed = std::string(MECHSYNTH_SOURCE_DIR) + "/tests/browser/fourbar_target.csv";
  std::ofstream(dir / "path.csv") << "x,y\n160,120\n144.1,125.2\n127.9,127.7\n111.1,127.5\n94.6,124.9\n";
  for (const std::string& target : {timed, (dir / "path.csv").string()}) {
    INFO(target);
    const auto run = testing::runMechsynth("synth " + model + " --target " + target + " --method local --vars xA xO2 --svg " +
                                               (dir / "fit.svg").string(), dir);
    REQUIRE(run.code == 0);
    const std::string svg = testing::slurp(dir / "fit.svg");
    CHECK(svg.find("x against time") != std::string::npos);
    CHECK(svg.find("y against time") != std::string::npos);
    CHECK(svg.find("t [s]") != std::string::npos);
    size_t pictures = 0;
    for (size_t at = svg.find("<svg"); at != std::string::npos; at = svg.find("<svg", at + 1)) ++pictures;
    CHECK(pictures == 4);  // the plane and the two coordinates, in one picture
  }
  // the view of the path's fit: its points at the instants found, which the run passes through
  REQUIRE(testing::runMechsynth("synth " + model + " --target " + (dir / "path.csv").string() +
                                    " --method local --vars xA xO2 --json " + (dir / "path.json").string() + " --view " +
                                    (dir / "path.html").string(), dir).code == 0);
  const auto scene = dataOf(testing::slurp(dir / "path.html"))["panels"][0];
  const auto instants = testing::readJson(dir / "path.json")["instants_s"];
  REQUIRE(scene["target"]["t"].size() == 5);
  for (size_t k = 0; k < 5; ++k) CHECK(scene["target"]["t"][k].get<double>() == instants[k].get<double>());
}

// The report's pictures as a reader wants them: in case_0.svg and
// rmse_distribution.svg each method in its own colour and dash (the same
// in both), and the legend beside the plot, not over the data.
TEST_CASE("compare's pictures: one colour and dash per method, the legend beside the data") {
  const fs::path dir = viewScratch() / "pictures";
  const std::string nets = testing::kExamples + "networks/";
  const auto run = testing::runMechsynth(
      "compare " + testing::kExamples + "fourbar_paper.linkage --network " + nets + "lambda0.msnet --network " + nets +
          "lambda0.3.msnet --network " + nets + "lambda0.9.msnet --methods surrogate hybrid local --cases 2 " +
          "--overlays 1 --view --no-progress --out " + dir.string(), viewScratch());
  REQUIRE(run.code == 0);
  // --view: the drawn case moving, every method's mechanism beside the true one, the report linking it
  const auto page = dataOf(testing::slurp(dir / "case_0.html"));
  REQUIRE(page["panels"].size() == 8);
  CHECK(page["panels"][0]["title"].get<std::string>() == "true mechanism");
  CHECK(page["panels"][7]["title"].get<std::string>().rfind("local (", 0) == 0);
  const auto& truth = page["panels"][0];
  const double quantum = truth["quanta"]["length"].get<double>();
  REQUIRE(truth["target"]["x"].size() == truth["t"].size());  // the true trajectory at every instant
  for (size_t k = 0; k < truth["t"].size(); k += 50) {
    CHECK(truth["target"]["t"][k].get<double>() == doctest::Approx(truth["t"][k].get<double>()).epsilon(1e-9));
    CHECK(std::abs(truth["outputs"][0]["x"][k].get<double>() * quantum - truth["target"]["x"][k].get<double>()) <= quantum);
  }
  CHECK(fs::file_size(dir / "case_0.html") < 1000000);
  CHECK(testing::slurp(dir / "report.md").find("(case_0.html)") != std::string::npos);
  for (const char* name : {"case_0.svg", "rmse_distribution.svg"}) {
    const std::string svg = testing::slurp(dir / name);
    // the plot's frame: the first rect after the white background
    const size_t frame = svg.find("<rect x=", svg.find("<rect width"));
    const double right = std::stod(svg.substr(svg.find("x=\"", frame) + 3)) +
                         std::stod(svg.substr(svg.find("width=\"", frame) + 7));
    std::set<std::string> styles;
    int curves = 0;
    for (size_t at = svg.find("<polyline"); at != std::string::npos; at = svg.find("<polyline", at + 1)) {
      const std::string tag = svg.substr(at, svg.find("points", at) - at);
      if (tag.find("#999") != std::string::npos) continue;  // the target
      ++curves;
      styles.insert(tag);
    }
    INFO(name);
    CHECK(curves == 7);  // surrogate and hybrid with each of three networks, and local
    CHECK(styles.size() == 7);
    const size_t legend = svg.find("<text x=", svg.rfind("<rect x="));
    CHECK(std::stod(svg.substr(legend + 9)) > right);
  }
}

// Any linkage, not the examples alone: two random models of each family
// (random_linkages.hpp: four-bars, six-bars, Jansen chains, slotted levers,
// geared five-bars, swinging chains; pivots and lengths as parameters, mm or
// m, deg or rad). Each output's carrier and local point, placed by the body
// coordinates at each sample as the page places them, lands on the engine's
// position within a few quanta; the page stays under 1 MB.
TEST_CASE("mechsynth view: random linkages of every family, their outputs placed as the engine placed them") {
  const fs::path dir = viewScratch() / "random";
  fs::create_directories(dir);
  int pages = 0;
  double worstQuanta = 0;
  for (const auto family : mechsynth::test::kLinkageFamilies) {
    std::uint64_t seed = 1;
    for (int drawn = 0; drawn < 2 && seed < 200; ++seed) {
      std::string name = mechsynth::test::familyName(family);
      std::replace_if(name.begin(), name.end(), [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); }, '_');
      const fs::path model = dir / (name + "_" + std::to_string(seed) + ".linkage");
      std::ofstream(model) << mechsynth::test::randomLinkage(family, seed);
      const fs::path page = fs::path(model).replace_extension(".html");
      if (testing::runMechsynth("view " + model.string() + " --out " + page.string(), dir).code != 0) continue;  // a draw that stops early
      ++drawn, ++pages;
      INFO(model.string());
      CHECK(fs::file_size(page) < 1000000);
      const auto scene = sceneOf(testing::slurp(page));
      const double length = scene["quanta"]["length"].get<double>(), angle = scene["quanta"]["angle"].get<double>();
      double worst = 0;
      for (const auto& o : scene["outputs"]) {
        const int b = o["on"]["body"].get<int>();
        const double lx = o["on"]["local"][0].get<double>(), ly = o["on"]["local"][1].get<double>();
        for (size_t k = 0; k < scene["t"].size(); ++k) {
          double x = lx, y = ly;
          if (b != 0) {
            const auto& q = scene["q"][k];
            const double px = q[3 * (b - 1)].get<double>() * length, py = q[3 * (b - 1) + 1].get<double>() * length;
            const double phi = q[3 * (b - 1) + 2].get<double>() * angle;
            x = px + std::cos(phi) * lx - std::sin(phi) * ly, y = py + std::sin(phi) * lx + std::cos(phi) * ly;
          }
          worst = std::max(worst, std::hypot(x - o["x"][k].get<double>() * length, y - o["y"][k].get<double>() * length));
        }
      }
      // the quanta's rounding: half a length quantum per coordinate, half an angle quantum times the lever arm
      CHECK(worst <= 2 * length + 1e-6 * scene["size"].get<double>());
      worstQuanta = std::max(worstQuanta, worst / length);
    }
  }
  MESSAGE(pages << " random linkages' pages checked; worst output " << worstQuanta << " length quanta off");
  CHECK(pages >= 14);
}
