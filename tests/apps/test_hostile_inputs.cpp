// Hostile input, as an adversarial user would bring it: each case
// through the built binary, with its exit code and message, under a memory
// cap of 1 GiB (address space; not under AddressSanitizer, which reserves
// terabytes) and a CPU cap of 10 s (50 s under the sanitizers). A case that
// crashed, hung or took the machine now either works or says why in time.
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include "mechsynth/common/checksum.hpp"
#include "mechsynth/common/folder_lock.hpp"
#include "cli_runs.hpp"
#include "scratch_folder.hpp"

namespace fs = std::filesystem;

namespace {

// GCC defines __SANITIZE_ADDRESS__; clang answers __has_feature.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

using mechsynth::testing::kBin;
using mechsynth::testing::kExamples;
using mechsynth::testing::slurp;
using Run = mechsynth::testing::CliRun;

fs::path scratch() {
  return mechsynth::testing::scratchFolder("mechsynth_hostile");
}

// The command under the caps: a limit hit is a signal (SIGKILL/SIGXCPU) or a
// bad_alloc, so the code is not 2 and the case fails.
Run run(const std::string& args) {
  return mechsynth::testing::runMechsynth(args, scratch(), kSanitized ? "ulimit -t 50; " : "ulimit -v 1048576; ulimit -t 10; ");
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string pendulumWith(const std::string& extra) {
  return "units length mm angle deg time s\npoint O = (0, 0)\npoint A = (0, -100)\nbody arm O A\n"
         "revolute O ground arm\ndrive arm angle = 30 * t\nsimulate t = 0 .. 1 samples 10\noutput A\n" +
         extra;
}

// The reference four-bar's text with one line replaced.
std::string paperWith(const std::string& from, const std::string& to) {
  std::string s = slurp(kExamples + "fourbar_paper.linkage");
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

#define CHECK_SAYS(r, code_, text)                                             \
  do {                                                                         \
    INFO("stderr: " << (r).err);                                               \
    CHECK((r).code == (code_));                                                \
    CHECK((r).err.find(text) != std::string::npos);                            \
  } while (0)

}  // namespace

TEST_CASE("hostile: /dev/zero and oversized files are exit 2 within the caps, for every reader") {
  const std::string model = kExamples + "fourbar_paper.linkage";
  CHECK_SAYS(run("simulate /dev/zero"), 2, "the linkage file holds more than 4 MiB");
  CHECK_SAYS(run("synth " + model + " --target /dev/zero --method local"), 2, "the target file holds more than 64 MiB");
  const fs::path target = scratch() / "target.csv";
  write(target, "t,x,y\n0,175,120\n0.5,160,130\n");
  CHECK_SAYS(run("synth " + model + " --target " + target.string() + " --method surrogate --surrogate /dev/zero"), 2,
             "the network file holds more than 64 MiB");
  const fs::path blank = scratch() / "blank.linkage";
  write(blank, std::string(50'000'000, '\n'));
  CHECK_SAYS(run("simulate " + blank.string()), 2, "holds more than 4 MiB");
  fs::remove(blank);
  // Just under the budget, 4 MiB of blank lines and comments is a file without a body, said at once.
  const fs::path nearly = scratch() / "nearly.linkage";
  std::string text;
  while (text.size() < (4u << 20) - 100) text += "# a comment\n\n\n";
  write(nearly, text);
  CHECK_SAYS(run("simulate " + nearly.string()), 2, "nearly.linkage:1:1: the file defines no body");
  // A CSV header of millions of commas costs no more than its first 10,000 columns.
  write(target, "t,x,y" + std::string(20'000'000, ',') + "\n0,1,2\n");
  CHECK_SAYS(run("synth " + model + " --target " + target.string() + " --method local"), 2, "more than 10000 columns");
}

TEST_CASE("hostile: large linkage files parse in linear time, deep ones without recursion, within the caps") {
  std::string points, chain, names;
  for (int i = 0; i < 100000; ++i) points += "point Q" + std::to_string(i) + " = (" + std::to_string(i) + ", 0)\n";
  const fs::path many = scratch() / "points.linkage";
  write(many, pendulumWith(points));
  Run r = run("simulate " + many.string());
  CHECK_SAYS(r, 0, "completed at t = 1 s");
  // 20,000 points each defined by one written later (about 5,000 overflowed the stack).
  chain = "point Q0 = (0, 0)\n";
  for (int i = 20000; i >= 1; --i) chain.insert(0, "point Q" + std::to_string(i) + " = Q" + std::to_string(i - 1) + " + (0, 0)\n");
  write(many, pendulumWith(chain));
  CHECK_SAYS(run("simulate " + many.string()), 0, "completed at t = 1 s");
  // 1,000 driven bodies (the rank analysis works on groups of coupled coordinates).
  std::string bodies = "units length mm angle deg time s\nsimulate t = 0 .. 1 samples 10\noutput A0\n";
  for (int i = 0; i < 1000; ++i) {
    const std::string k = std::to_string(i);
    bodies += "point O" + k + " = (" + std::to_string(10 * i) + ", 0)\npoint A" + k + " = (" + std::to_string(10 * i) +
              ", 5)\nbody b" + k + " O" + k + " A" + k + "\nrevolute O" + k + " ground b" + k + "\ndrive b" + k +
              " angle = t\n";
  }
  write(many, bodies);
  CHECK_SAYS(run("simulate " + many.string()), 0, "completed at t = 1 s");
  // 2,000 independently driven cranks (the issue asks 10 s at most).
  std::string more = bodies;
  for (int i = 1000; i < 2000; ++i) {
    const std::string k = std::to_string(i);
    more += "point O" + k + " = (" + std::to_string(10 * i) + ", 0)\npoint A" + k + " = (" + std::to_string(10 * i) +
            ", 5)\nbody b" + k + " O" + k + " A" + k + "\nrevolute O" + k + " ground b" + k + "\ndrive b" + k +
            " angle = t\n";
  }
  write(many, more);
  CHECK_SAYS(run("simulate " + many.string()), 0, "completed at t = 1 s");
  // More bodies than kMaxBodies: said up front, before any analysis.
  std::string most = "units length mm angle deg time s\nsimulate t = 0 .. 1 samples 10\noutput A0\npoint O = (0, 0)\n"
                     "point A0 = (0, 5)\n";
  for (int i = 0; i <= 100000; ++i) most += "body b" + std::to_string(i) + " O A0\n";
  write(many, most);
  CHECK_SAYS(run("simulate " + many.string()), 2, "the model has 100001 moving bodies; mechsynth analyses at most 100000");
  // 200 parameters with 10,000-character names and a misspelt use: the hint is skipped, the error immediate.
  std::string params;
  const std::string longName = "p" + std::string(10000, 'x');
  for (int i = 0; i < 200; ++i) params += "param " + longName + std::to_string(i) + " = 1 in [0, 2]\n";
  write(many, params + pendulumWith("point B = (0, " + longName + "y)\n"));
  CHECK_SAYS(run("simulate " + many.string()), 2, "unknown name 'p");
}

TEST_CASE("hostile: a run that would record more than its budget is refused with the sizes, exit 2") {
  const fs::path big = scratch() / "big.linkage";
  write(big, paperWith("samples 500", "samples 10000000") + "output A\noutput B\n");
  CHECK_SAYS(run("simulate " + big.string()), 2, "would record");
  CHECK_SAYS(run("simulate " + big.string()), 2, "more than the 256 MiB a run may hold");
  write(big, paperWith("samples 500", "samples 2000000"));
  CHECK_SAYS(run("simulate " + big.string() + " --sensitivities"), 2, "sensitivities");
  // Within the budget, a long run works and its CSV is streamed.
  write(big, paperWith("samples 500", "samples 1000000"));
  const fs::path csv = scratch() / "long.csv";
  CHECK_SAYS(run("simulate " + big.string() + " --csv " + csv.string()), 0, "completed");
  std::ifstream in(csv);
  long lines = 0;
  for (std::string l; std::getline(in, l);) ++lines;
  CHECK(lines == 1000001);
  fs::remove(csv);
}

TEST_CASE("hostile: damaged dataset files are refused by train and by a rerun of dataset, exit 2") {
  const std::string model = kExamples + "fourbar_paper.linkage";
  const fs::path good = scratch() / "good";
  REQUIRE(run("dataset " + model + " --random 300 --seed 3 --no-progress --out " + good.string()).code == 0);
  const nlohmann::json meta = nlohmann::json::parse(slurp(good / "meta.json"));
  REQUIRE(meta.contains("checksums"));
  auto copy = [&](const std::string& name) {
    const fs::path d = scratch() / name;
    fs::remove_all(d);
    fs::copy(good, d, fs::copy_options::recursive);
    return d;
  };
  auto flip = [](const fs::path& file, size_t at) {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(at));
    char c = 0;
    f.read(&c, 1);
    f.seekp(static_cast<std::streamoff>(at));
    c = static_cast<char>(c ^ 0x10);
    f.write(&c, 1);
  };
  const std::string train = "train --epochs 1 --no-progress --out " + (scratch() / "net.msnet").string() + " ";
  // Two bytes flipped in the middle of the trajectories: finite values, caught by the checksum.
  const fs::path traj = copy("traj");
  const auto size = fs::file_size(traj / "trajectories.npy");
  flip(traj / "trajectories.npy", size / 2), flip(traj / "trajectories.npy", size / 2 + 1);
  CHECK_SAYS(run(train + traj.string()), 2, "trajectories.npy does not match its checksum");
  CHECK_SAYS(run("dataset " + model + " --random 300 --seed 3 --no-progress --out " + traj.string()), 2,
             "the finished dataset is damaged");
  // One index entry flipped.
  const fs::path index = copy("index");
  flip(index / "index.npy", fs::file_size(index / "index.npy") - 8);
  CHECK_SAYS(run(train + index.string()), 2, "index.npy does not match its checksum");
  // A wrong count in meta.json.
  const fs::path counts = copy("counts");
  nlohmann::json m = meta;
  m["counts"]["valid"] = m["counts"]["valid"].get<int64_t>() - 1;
  write(counts / "meta.json", m.dump(1));
  CHECK_SAYS(run(train + counts.string()), 2, "counts do not add up");
  m = meta;
  m["counts"]["valid"] = m["counts"]["valid"].get<int64_t>() - 1;
  m["counts"]["singular"] = m["counts"]["singular"].get<int64_t>() + 1;
  m["counts"]["singular_by_cause"].begin().value() = m["counts"]["singular_by_cause"].begin().value().get<int64_t>() + 1;
  write(counts / "meta.json", m.dump(1));
  CHECK_SAYS(run(train + counts.string()), 2, "meta.json counts");
  // A header of another length than meta.json says (the data's checksum does not cover it).
  const fs::path header = copy("header");
  m = meta;
  m["checksums"]["params.npy"]["header_bytes"] = m["checksums"]["params.npy"]["header_bytes"].get<int64_t>() + 64;
  write(header / "meta.json", m.dump(1));
  CHECK_SAYS(run(train + header.string()), 2, "params.npy has a header of");
  // A folder of an earlier version, whose checksums are of the whole files:
  // read, and a flipped byte still caught.
  const fs::path earlier = copy("earlier");
  m = meta;
  for (const char* f : {"params.npy", "trajectories.npy", "index.npy"})
    m["checksums"][f] = {{"bytes", fs::file_size(earlier / f)}, {"xxh3", mechsynth::common::xxh3Hex(slurp(earlier / f))}};
  write(earlier / "meta.json", m.dump(1));
  CHECK(run(train + earlier.string()).code == 0);
  flip(earlier / "params.npy", fs::file_size(earlier / "params.npy") - 3);
  CHECK_SAYS(run(train + earlier.string()), 2, "params.npy does not match its checksum");
  // The same folder twice would put the validation sets among the training sets.
  CHECK_SAYS(run(train + good.string() + " " + good.string()), 2, "is given twice");
  CHECK_SAYS(run(train + good.string() + " " + copy("again").string()), 2, "is in more than one of the folders");
}

TEST_CASE("hostile: an output that cannot be written is a file fault, exit 2, not a numerical failure") {
  const Run csv = run("simulate " + kExamples + "pendulum.linkage --csv /proc/mechsynth/no.csv");
  CHECK(csv.code == 2);
  CHECK(csv.err.find("cannot ") != std::string::npos);
  CHECK(csv.err.find("/proc/mechsynth/no.csv") != std::string::npos);
  const Run data = run("dataset " + kExamples + "fourbar_paper.linkage --random 5 --no-progress --out /proc/mechsynth_data");
  CHECK(data.code == 2);
  CHECK(data.err.find("cannot create '/proc/mechsynth_data'") != std::string::npos);
}

TEST_CASE("hostile: a dataset run into a folder another run writes is refused at its start, exit 2") {
  const std::string model = kExamples + "fourbar_paper.linkage";
  const fs::path busy = scratch() / "busy";
  const std::string job = "dataset " + model + " --random 20 --seed 3 --no-progress --out " + busy.string();
  {
    const mechsynth::common::FolderLock other(busy.string(), "test");  // as a run started before
    const Run refused = run(job);
    CHECK(refused.code == 2);
    CHECK(refused.err.find("'" + busy.string() + "' is being written by another dataset run (process " +
                           std::to_string(::getpid()) + ")") != std::string::npos);
    CHECK_FALSE(fs::exists(busy / "job.json"));  // nothing of the refused run is left
  }
  CHECK(run(job).code == 0);  // the folder free again
}

TEST_CASE("hostile: a network trained for another model is refused where it is used, naming the difference") {
  const std::string net = kExamples + "networks/lambda0.msnet";
  struct Other {
    std::string from, to, says;
  };
  const Other others[] = {
      {"param xA  = 70   in [0, 140]", "param xA  = 70   in [0, 150]", "param xA = 0 in [0, 150]"},
      {"drive crank angle = 30 * t", "drive crank angle = 40 * t", "drive crank angle"},
      {"output E", "output A", "output A"},
      {"samples 500", "samples 400", "samples 400"},
  };
  for (const auto& o : others) {
    INFO(o.to);
    const fs::path model = scratch() / "other.linkage", csv = scratch() / "other.csv", target = scratch() / "t.csv";
    write(model, paperWith(o.from, o.to));
    REQUIRE(run("simulate " + model.string() + " --csv " + csv.string()).code == 0);
    // the simulated output point's t, x, y as the target
    std::ifstream in(csv);
    std::string head, line, out = "t,x,y\n";
    std::getline(in, head);
    while (std::getline(in, line)) {
      std::stringstream ls(line);
      std::string t, x, y;
      std::getline(ls, t, ','), std::getline(ls, x, ','), std::getline(ls, y, ',');
      out += t + "," + x + "," + y + "\n";
    }
    write(target, out);
    for (const char* method : {"surrogate", "hybrid"}) {
      const Run r = run("synth " + model.string() + " --target " + target.string() + " --method " + method +
                        " --surrogate " + net);
      CHECK_SAYS(r, 2, "the network does not fit this model: it was trained for another model");
      CHECK_SAYS(r, 2, o.says);
    }
    CHECK_SAYS(run("compare " + model.string() + " --network " + net + " --cases 2 --methods surrogate --out " +
                   (scratch() / "cmp").string()),
               2, "the network does not fit this model");
  }
  // The same model written another way (the drive in radians, other nominal values and steps) fits.
  const fs::path model = scratch() / "same.linkage";
  std::string same = paperWith("drive crank angle = 30 * t", "drive crank angle = 0.52359877559829882 * t");
  same.replace(same.find("angle deg"), 9, "angle rad");
  same.replace(same.find("step 10"), 7, "step 5");
  same.replace(same.find("= 70 "), 5, "= 71 ");
  write(model, same);
  CHECK_SAYS(run("compare " + model.string() + " --network " + net + " --cases 2 --methods surrogate --out " +
                 (scratch() / "cmp").string()),
             0, "");
}

TEST_CASE("hostile: seeds and counts take whole numbers only, bad jobs are exit 2") {
  const std::string model = kExamples + "fourbar_paper.linkage", out = " --out " + (scratch() / "ds").string();
  CHECK_SAYS(run("dataset " + model + " --random 10 --seed -1" + out), 2, "'-1' is not a whole number");
  CHECK_SAYS(run("dataset " + model + " --random 10 --seed 1e20" + out), 2, "'1e20' is not a whole number");
  CHECK_SAYS(run("dataset " + model + " --random 10 --seed 99999999999999999999" + out), 2,
             "is larger than 18446744073709551615");
  CHECK_SAYS(run("dataset " + model + " --random 1e20" + out), 2, "'1e20' is not a whole number");
  CHECK_SAYS(run("dataset " + model + " --random 9223372036854775807" + out), 2, "more than the 10^12 one folder holds");
  CHECK_SAYS(run("compare --cases 2.5 --out " + (scratch() / "c").string()), 2, "2.5");
  CHECK_SAYS(run("compare --seed 2.5 --out " + (scratch() / "c").string()), 2, "'2.5' is not a whole number");
  const fs::path huge = scratch() / "huge.linkage";
  write(huge, paperWith("param yO2 = 40   in [0, 90]    step 10", "param yO2 = 40   in [0, 90]    step 1e-300"));
  CHECK_SAYS(run("dataset " + huge.string() + " --grid" + out), 2, "the grid has more than 2^63 sets");
}

TEST_CASE("hostile: a singular synthesis result says where it stops and the RMSE of the points it reaches") {
  const std::string model = kExamples + "fourbar_paper.linkage";
  const fs::path target = scratch() / "sing.csv", json = scratch() / "sing.json";
  write(target, "t,x,y\n0,175,120\n0.1,170.7,123.4\n0.2,166.1,126.4\n0.3,161.3,128.9\n0.4,156.3,130.9\n0.5,151.3,"
                "132.4\n0.6,146.3,133.4\n0.7,141.4,133.9\n0.8,136.6,134\n0.9,132,133.6\n");
  // Every design in this box locks up before the crank reaches 30 degrees.
  const Run r = run("synth " + model + " --target " + target.string() +
                    " --method local --vars xB,xO2 --bound xB=270:270.01 --bound xO2=270:270.01 --json " + json.string());
  INFO(r.out << r.err);
  CHECK(r.code == 3);
  CHECK(r.out.find("target points it reaches: the design is singular (singular configuration") != std::string::npos);
  const auto j = nlohmann::json::parse(slurp(json));
  CHECK(j["singular"].get<bool>());
  CHECK(j["points_reached"].get<int>() < 10);
  CHECK(j["points_reached"].get<int>() > 0);
  // The RMSE is over the reached points; the objective adds the penalty of
  // each point not reached (the largest design range squared, at least 1 mm^2).
  const double rmse = j["rmse_mm"].get<double>(), objective = j["objective"].get<double>();
  const auto reached = j["points_reached"].get<double>();
  CHECK(objective * 10 == doctest::Approx(rmse * rmse * reached + (10 - reached) * 1.0).epsilon(1e-9));
  CHECK(j["singular_cause"].get<std::string>().find("t = ") != std::string::npos);
  CHECK(j["stop"].get<std::string>() == "singular");
}

TEST_CASE("hostile: --csv /dev/stdout writes into a pipe and into a redirect, never beside them") {
  const std::string model = kExamples + "fourbar_paper.linkage";
  // a redirect: /dev/stdout is a link through /proc to the file the shell opened
  const Run r = run("simulate " + model + " --csv /dev/stdout");
  CHECK(r.code == 0);
  CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 501);
  CHECK(r.out.rfind("t,E.x,E.y,", 0) == 0);
  // a pipe: the link's target reads "pipe:[...]", which is no path
  const fs::path lines = scratch() / "lines.txt";
  const std::string cmd = "bash -c '" + kBin + " simulate " + model + " --csv /dev/stdout 2>/dev/null | wc -l > " +
                          lines.string() + "'";
  CHECK(std::system(cmd.c_str()) == 0);
  CHECK(std::stoi(slurp(lines)) == 501);
}
