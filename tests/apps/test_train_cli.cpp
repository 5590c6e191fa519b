// `mechsynth train` and `compare --lambda-sweep` through the command line:
// the files each epoch writes, resuming bit for bit, warm starts, the
// sweep's networks and report, and their refusals (exit 2).
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "cli_runs.hpp"
#include "scratch_folder.hpp"

namespace fs = std::filesystem;
using namespace mechsynth;

namespace {

using testing::Csv;
using testing::kExamples;
using testing::readCsv;
using testing::readJson;
using Run = testing::CliRun;

fs::path scratch() {
  return mechsynth::testing::scratchFolder("mechsynth_train_cli");
}

Run runCli(const std::string& args) { return testing::runMechsynth(args, scratch()); }

}  // namespace

TEST_CASE("mechsynth train: model, CSV, SVG and checkpoint after each epoch, --resume, refusals are exit 2") {
  const fs::path d = scratch() / "train";
  fs::remove_all(d);
  REQUIRE(runCli("dataset " + kExamples + "fourbar_paper.linkage --random 160 --seed 9 --out " + (d / "ds").string() +
                 " --no-progress")
              .code == 0);
  const std::string base = "train " + (d / "ds").string() + " --out " + (d / "net.msnet").string() +
                           " --batch 16 --threads 2 --rmse-samples 8 --no-progress";
  REQUIRE(runCli(base + " --epochs 1").code == 0);
  for (const char* f : {"net.msnet", "net.msnet.checkpoint", "net.msnet.epochs.csv", "net.msnet.loss.svg"})
    CHECK_MESSAGE(fs::exists(d / f), f);
  CHECK(readCsv(d / "net.msnet.epochs.csv")["epoch"].size() == 1);

  const Run again = runCli(base + " --epochs 2");
  CHECK(again.code == 2);
  CHECK(again.err.find("exists: pass --resume") != std::string::npos);
  REQUIRE(runCli(base + " --epochs 2 --resume").code == 0);
  const Csv csv = readCsv(d / "net.msnet.epochs.csv");
  CHECK(csv["epoch"] == std::vector<double>{1, 2});
  CHECK(csv["val_rmse_mm"][1] > 0);
  CHECK(csv["samples_per_s"][1] > 0);

  const Run notData = runCli("train " + kExamples + " --out " + (d / "x.msnet").string());
  CHECK(notData.code == 2);
  CHECK(notData.err.find("not a finished dataset") != std::string::npos);
  const Run otherLinkage = runCli(base + " --epochs 3 --resume --model " + kExamples + "pendulum.linkage");
  CHECK(otherLinkage.code == 2);
  CHECK(otherLinkage.err.find("is not the linkage file the dataset was made from") != std::string::npos);
}

TEST_CASE("mechsynth train --resume through the command line is bit for bit, with a learning-rate decay and physics") {
  const fs::path d = scratch() / "train_resume";
  fs::remove_all(d);
  REQUIRE(runCli("dataset " + kExamples + "fourbar_paper.linkage --random 160 --seed 9 --out " + (d / "ds").string() +
                 " --no-progress")
              .code == 0);
  auto train = [&](const std::string& out, const std::string& more) {
    return runCli("train " + (d / "ds").string() + " --out " + (d / out).string() +
                  " --batch 16 --threads 2 --rmse-samples 8 --lambda 0.3 --lr-decay 0.7 --seed 5 --no-progress " + more);
  };
  REQUIRE(train("straight.msnet", "--epochs 3").code == 0);
  REQUIRE(train("resumed.msnet", "--epochs 1").code == 0);
  REQUIRE(train("resumed.msnet", "--epochs 2 --resume").code == 0);
  const Run last = train("resumed.msnet", "--epochs 3 --resume");
  REQUIRE_MESSAGE(last.code == 0, last.err);
  std::ifstream a(d / "straight.msnet", std::ios::binary), b(d / "resumed.msnet", std::ios::binary);
  const std::string sa((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
  const std::string sb((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>());
  CHECK(sa.size() > 90000);
  CHECK(sa == sb);  // the same weights, bit for bit, after 1 + 1 + 1 epochs as after 3
  const Csv ca = readCsv(d / "straight.msnet.epochs.csv"), cb = readCsv(d / "resumed.msnet.epochs.csv");
  CHECK(ca["total_loss"] == cb["total_loss"]);
  CHECK(ca["learning_rate"] == cb["learning_rate"]);
  CHECK(ca["learning_rate"][2] == doctest::Approx(ca["learning_rate"][0] * 0.49));  // the decay ran
  CHECK(ca["val_rmse_mm"] == cb["val_rmse_mm"]);
}

TEST_CASE("mechsynth train --init: a warm start keeps the trained weights, a resume needs the same start") {
  const fs::path d = scratch() / "train_init";
  fs::remove_all(d);
  // the linkage by a relative path: meta.json must still name it absolutely
  const std::string relative = fs::relative(kExamples + "fourbar_paper.linkage").string();
  REQUIRE(relative.front() != '/');
  REQUIRE(runCli("dataset " + relative + " --random 160 --seed 9 --out " + (d / "ds").string() +
                 " --no-progress")
              .code == 0);
  {  // the linkage is named absolutely, so `train` finds it from any working directory
    std::ifstream meta(d / "ds" / "meta.json");
    const std::string text((std::istreambuf_iterator<char>(meta)), std::istreambuf_iterator<char>());
    CHECK(text.find("\"file\": \"/") != std::string::npos);
  }
  const std::string data = "train " + (d / "ds").string() + " --batch 16 --threads 2 --rmse-samples 8 --no-progress";
  REQUIRE(runCli(data + " --out " + (d / "a.msnet").string() + " --epochs 3").code == 0);
  // An almost frozen second run (lr 1e-12): from the trained network its
  // validation loss is the first run's last; from fresh weights it is not.
  REQUIRE(runCli(data + " --out " + (d / "warm.msnet").string() + " --epochs 1 --lr 1e-12 --init " +
                 (d / "a.msnet").string())
              .code == 0);
  REQUIRE(runCli(data + " --out " + (d / "cold.msnet").string() + " --epochs 1 --lr 1e-12").code == 0);
  const double trained = readCsv(d / "a.msnet.epochs.csv")["val_data_loss"].back();
  const double warm = readCsv(d / "warm.msnet.epochs.csv")["val_data_loss"].back();
  const double cold = readCsv(d / "cold.msnet.epochs.csv")["val_data_loss"].back();
  MESSAGE("validation data loss: trained " << trained << ", warm start " << warm << ", fresh " << cold);
  CHECK(std::abs(warm - trained) < 1e-6 * trained);
  CHECK(std::abs(cold - trained) > 0.05 * trained);

  const std::string warmRun = data + " --out " + (d / "warm.msnet").string() + " --lr 1e-12 --epochs 2 --resume";
  const Run noStart = runCli(warmRun);
  CHECK(noStart.code == 2);
  CHECK(noStart.err.find("made with other options") != std::string::npos);
  CHECK(runCli(warmRun + " --init " + (d / "a.msnet").string()).code == 0);
  const Run self = runCli(data + " --out " + (d / "a.msnet").string() + " --init " + (d / "a.msnet").string());
  CHECK(self.code == 2);
  CHECK(self.err.find("would be overwritten") != std::string::npos);
  const Run foreign = runCli(data + " --out " + (d / "b.msnet").string() + " --init " + kExamples + "pendulum.linkage");
  CHECK(foreign.code == 2);
  CHECK(foreign.err.find("--init") != std::string::npos);
}

TEST_CASE("mechsynth compare --lambda-sweep: one network per lambda, the curve in the report, a rerun takes them") {
  const fs::path d = scratch() / "sweep";
  fs::remove_all(d);
  REQUIRE(runCli("dataset " + kExamples + "fourbar_paper.linkage --random 160 --seed 9 --out " + (d / "ds").string() +
                 " --no-progress")
              .code == 0);
  const std::string cmd = "compare --methods surrogate --cases 3 --overlays 0 --no-progress --out " +
                          (d / "rep").string() + " --lambda-sweep " + (d / "ds").string() +
                          " --sweep-lambdas 0,1 --sweep-epochs 1";
  REQUIRE(runCli(cmd).code == 0);
  const nlohmann::json j = readJson(d / "rep" / "report.json");
  REQUIRE(j["lambda_sweep"].size() == 2);
  CHECK(fs::exists(d / "rep" / "lambda_sweep.svg"));
  for (size_t k = 0; k < 2; ++k) {
    const auto& p = j["lambda_sweep"][k];
    CHECK(p["lambda"].get<double>() == static_cast<double>(k));
    // the curve's points are the networks' own last epoch and their results on the cases
    const std::string label = "lambda" + std::to_string(k);
    CHECK(p["val_rmse_mean_mm"].get<double>() ==
          doctest::Approx(readCsv(d / "rep" / "sweep" / (label + ".msnet.epochs.csv"))["val_rmse_mm"].back()).epsilon(1e-6));
    std::vector<double> rmse;
    for (const auto& c : j["per_case"]) rmse.push_back(c["results"]["surrogate sweep " + label]["rmse_mm"].get<double>());
    std::sort(rmse.begin(), rmse.end());
    CHECK(p["cases_rmse_median_mm"].get<double>() == doctest::Approx(rmse[1]).epsilon(1e-12));
    CHECK(rmse[1] > 0);
  }
  const std::string report = [&] {
    std::ifstream in(d / "rep" / "report.md");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }();
  CHECK(report.find("The network alone against lambda") != std::string::npos);
  // a rerun takes the finished networks instead of training them again
  const Run again = runCli(cmd);
  REQUIRE(again.code == 0);
  CHECK(again.err.find("resuming after epoch 1") != std::string::npos);
  CHECK(readCsv(d / "rep" / "sweep" / "lambda1.msnet.epochs.csv")["epoch"].size() == 1);
  CHECK(readJson(d / "rep" / "report.json")["lambda_sweep"] == j["lambda_sweep"]);
}

TEST_CASE("mechsynth compare --lambda-sweep --sweep-seeds: each lambda's networks summarised by mean and spread") {
  const fs::path d = scratch() / "sweep_seeds";
  fs::remove_all(d);
  REQUIRE(runCli("dataset " + kExamples + "fourbar_paper.linkage --random 160 --seed 9 --out " + (d / "ds").string() +
                 " --no-progress")
              .code == 0);
  REQUIRE(runCli("compare --methods surrogate --cases 4 --overlays 0 --no-progress --threads 1 --out " +
                 (d / "rep").string() + " --lambda-sweep " + (d / "ds").string() +
                 " --sweep-lambdas 0,0.5 --sweep-seeds 3 --sweep-epochs 1")
              .code == 0);
  const nlohmann::json j = readJson(d / "rep" / "report.json");
  REQUIRE(j["lambda_sweep"].size() == 6);
  REQUIRE(j["lambda_summary"].size() == 2);
  for (size_t l = 0; l < 2; ++l) {
    // the summary recomputed from the networks' own entries: mean, sample sd, range
    std::vector<double> v;
    for (const auto& p : j["lambda_sweep"])
      if (p["lambda"].get<double>() == 0.5 * static_cast<double>(l)) v.push_back(p["cases_rmse_median_mm"]);
    REQUIRE(v.size() == 3);
    const double mean = (v[0] + v[1] + v[2]) / 3;
    const double sd = std::sqrt(((v[0] - mean) * (v[0] - mean) + (v[1] - mean) * (v[1] - mean) + (v[2] - mean) * (v[2] - mean)) / 2);
    const auto& s = j["lambda_summary"][l]["cases_rmse_median_mm"];
    CHECK(j["lambda_summary"][l]["networks"] == 3);
    CHECK(s["mean"].get<double>() == doctest::Approx(mean).epsilon(1e-12));
    CHECK(s["sd"].get<double>() == doctest::Approx(sd).epsilon(1e-9));
    CHECK(s["min"].get<double>() == *std::min_element(v.begin(), v.end()));
    CHECK(s["max"].get<double>() == *std::max_element(v.begin(), v.end()));
    CHECK(sd > 0);  // the seeds give different networks
  }
  // one file per lambda and seed, seeds 1, 2, 3
  for (const char* name : {"lambda0_seed1", "lambda0_seed3", "lambda0.5_seed2"})
    CHECK(fs::exists(d / "rep" / "sweep" / (std::string(name) + ".msnet")));
  std::ifstream in(d / "rep" / "report.md");
  std::stringstream md;
  md << in.rdbuf();
  CHECK(md.str().find("3 seeds per lambda") != std::string::npos);
  CHECK(md.str().find(" ± ") != std::string::npos);
}
