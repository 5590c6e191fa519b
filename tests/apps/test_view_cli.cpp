// `mechsynth view` through the command line: the page is one file with its
// data inline and no external resource, its data the run's own positions
// (within the page's quanta), a run that stops early drawn up to its stop
// with the cause (exit 3), and bad input refused (exit 2).
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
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
