// `mechsynth compare --require`: a designer's requirements imposed in every
// method's search, as `synth --require` imposes them, checked on the
// designs each method returns; a model they cannot apply to is exit 2.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_runs.hpp"
#include "scratch_folder.hpp"

namespace fs = std::filesystem;
using namespace mechsynth;

namespace {

fs::path dir() { return testing::scratchFolder("mechsynth_compare_cli"); }

// (p + q - s - l) / l of fourbar9's links r1 (ground), r2, r3, r4
double grashofMargin(const nlohmann::json& params) {
  std::array<double, 4> v{params[0].get<double>(), params[1].get<double>(), params[2].get<double>(),
                          params[3].get<double>()};
  std::sort(v.begin(), v.end());
  return (v[1] + v[2] - v[0] - v[3]) / v[3];
}

}  // namespace

TEST_CASE("compare --require grashof-margin: every method's design keeps the margin on noisy paths" *
          doctest::test_suite("slow")) {
  const std::string model = testing::kExamples + "classical/fourbar9.linkage";
  const fs::path out = dir() / "margin";
  const testing::CliRun r = testing::runMechsynth(
      "compare " + model + " --timing free --noise 0.5% --methods local,global --starts 4 --cases 3 --seed 5 " +
          "--require grashof-margin=0.1 --overlays 0 --no-progress --out " + out.string(),
      dir());
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto report = nlohmann::json::parse(testing::slurp(out / "report.json"));
  CHECK(report.at("require") == nlohmann::json::array({"grashof-margin=0.1"}));
  CHECK(testing::slurp(out / "report.md").find("`grashof-margin=0.1`") != std::string::npos);
  REQUIRE(report.at("per_case").size() == 3);
  double least = 1.0;
  for (const auto& c : report.at("per_case"))
    for (const char* m : {"local", "global"}) {
      const auto& res = c.at("results").at(m);
      if (res.at("singular").get<bool>()) continue;
      least = std::min(least, grashofMargin(res.at("parameters")));
    }
  MESSAGE("least Grashof margin over the designs: " << least);
  // the penalty's slack at an optimum pressed against the margin: 1e-3 of the longest link
  CHECK(least >= 0.1 - 1e-3);
}

TEST_CASE("compare --require on a model that is no four-bar, or a word it does not know: exit 2 saying why") {
  const testing::CliRun six = testing::runMechsynth(
      "compare " + testing::kExamples + "slider_crank_offset.linkage --timing free --methods local --cases 1 " +
          "--require grashof-crank --overlays 0 --no-progress --out " + (dir() / "six").string(),
      dir());
  CHECK(six.code == 2);
  CHECK(six.err.find("four-bar") != std::string::npos);
  const testing::CliRun word = testing::runMechsynth(
      "compare " + testing::kExamples + "classical/fourbar9.linkage --timing free --methods local --cases 1 " +
          "--require stiff --overlays 0 --no-progress --out " + (dir() / "word").string(),
      dir());
  CHECK(word.code == 2);
  CHECK(word.err.find("--require stiff") != std::string::npos);
}
