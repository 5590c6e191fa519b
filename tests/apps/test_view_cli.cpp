// `mechsynth view` through the command line: the page is one file with its
// data inline and no external resource, its data the run's own positions
// (within the page's quanta), a run that stops early drawn up to its stop
// with the cause (exit 3), and bad input refused (exit 2).
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <string>

#include "cli_runs.hpp"
#include "scratch_folder.hpp"

namespace fs = std::filesystem;
using namespace mechsynth;

namespace {

fs::path viewScratch() { return mechsynth::testing::scratchFolder("mechsynth_view_cli"); }

// The scene's JSON from a page (between its script element's tags, "<\/" unescaped).
nlohmann::json sceneOf(const std::string& page) {
  const std::string open = "<script id=\"scene\" type=\"application/json\">";
  const size_t a = page.find(open) + open.size(), b = page.find("</script>", a);
  REQUIRE(b != std::string::npos);
  std::string data = page.substr(a, b - a);
  for (size_t at = data.find("<\\/"); at != std::string::npos; at = data.find("<\\/", at)) data.replace(at, 3, "</");
  return nlohmann::json::parse(data);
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
  const auto& t = scene["t"];
  REQUIRE(t.size() == csv["t"].size());
  const double quantum = scene["quanta"]["length"].get<double>();
  double worst = 0;
  for (size_t k = 0; k < t.size(); ++k) {
    worst = std::max(worst, std::abs(scene["outputs"][0]["x"][k].get<double>() * quantum - csv["G.x"][k]));
    worst = std::max(worst, std::abs(scene["outputs"][0]["y"][k].get<double>() * quantum - csv["G.y"][k]));
  }
  CHECK(worst <= 0.5 * quantum + 1e-12);
  CHECK(quantum < 1e-4);  // mm: the model's size is about 50 mm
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

TEST_CASE("mechsynth synth --view: the fitted design's motion with the target's points") {
  const fs::path dir = viewScratch();
  const std::string target = std::string(MECHSYNTH_SOURCE_DIR) + "/tests/browser/fourbar_target.csv";
  const auto run = testing::runMechsynth("synth " + testing::kExamples + "fourbar_paper.linkage --target " + target +
                                             " --method local --vars xA xO2 --json " + (dir / "fit.json").string() +
                                             " --view " + (dir / "fit.html").string(), dir);
  REQUIRE(run.code == 0);
  const auto scene = sceneOf(testing::slurp(dir / "fit.html"));
  const auto fit = testing::readJson(dir / "fit.json");
  REQUIRE(scene["target"]["x"].size() == 5);
  CHECK(scene["target"]["t"].size() == 5);
  CHECK(scene["target"]["x"][0].get<double>() == doctest::Approx(160.0).epsilon(1e-12));
  for (const auto& p : scene["parameters"])
    CHECK(p["value"].get<double>() == fit["parameters"][p["name"].get<std::string>()].get<double>());
  CHECK(scene["title"].get<std::string>().find("local: RMSE") != std::string::npos);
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
          "--overlays 1 --no-progress --out " + dir.string(), viewScratch());
  REQUIRE(run.code == 0);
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
