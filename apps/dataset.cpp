// `mechsynth dataset MODEL (--grid | --random N) [--seed S] --out DIR
// [--threads T] [--shard K/M] [--limit N]`: a training set (see synth/dataset/dataset.hpp).
// `mpirun -np N mechsynth dataset ...`: N ranks share it (the folder must be
// one they all see), the files the same bytes as one process's.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "apps/commands.hpp"
#include "apps/mpi_ranks.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/synth/dataset/dataset.hpp"

namespace mechsynth::apps {

namespace {

struct DatasetCommand {
  std::string model, out, shard = "0/1";
  bool grid = false;
  int64_t random = -1;
  double tol = 0;  ///< 0: the dataset's default (synth/dataset/dataset.hpp)
  synth::DatasetOptions opt;
};

void parseShard(const std::string& s, synth::DatasetOptions& o) {
  const auto slash = s.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    size_t a = 0, b = 0;
    o.shard = std::stoi(s.substr(0, slash), &a);
    o.shards = std::stoi(s.substr(slash + 1), &b);
    if (a != slash || b != s.size() - slash - 1 || o.shards < 1 || o.shard < 0 || o.shard >= o.shards)
      throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw ExitError(2, "--shard " + s + ": expected K/M with 0 <= K < M (the sets whose number is K mod M)");
  }
}

int runDataset(DatasetCommand& c) {
  if (c.grid == (c.random >= 0)) throw ExitError(2, "give exactly one of --grid and --random N");
  const multibody::Model model = multibody::loadLinkage(c.model);
  std::ifstream in(c.model, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  auto& o = c.opt;
  o.mode = c.grid ? synth::DatasetOptions::Mode::Grid : synth::DatasetOptions::Mode::Random;
  o.random_count = c.random;
  o.out = c.out;
  if (c.tol > 0) o.simulator.rtol = c.tol;
  parseShard(c.shard, o);
  // meta.json names the linkage absolutely: `train` finds it from any folder
  const std::string path = std::filesystem::absolute(c.model).lexically_normal().string();
  o.ranks = &worldRanks();  // under mpirun the ranks share the job's chunks
  const synth::DatasetSummary s = synth::generateDataset(model, text.str(), path, o);
  if (!worldRanks().root()) return 0;  // rank 0 speaks for the job
  if (s.already_complete) std::cerr << "'" << c.out << "' is already complete; nothing to do\n";
  std::cout << s.briefReport() << " -> " << c.out << "\n";
  return 0;
}

}  // namespace

void addDatasetCommand(CLI::App& app) {
  auto c = std::make_shared<DatasetCommand>();
  auto* cmd = app.add_subcommand("dataset", "simulate a grid or random sample of a model's parameters into .npy files");
  cmd->add_option("model", c->model, "linkage file")->required();
  cmd->add_flag("--grid", c->grid, "every set of the parameters' grid (ranges and steps)");
  cmd->add_option("--random", c->random, "N uniform random sets in the ranges")->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", c->opt.seed, "seed of the random sets");
  cmd->add_option("--out", c->out, "output folder (a rerun resumes it)")->required();
  cmd->add_option("--threads", c->opt.threads, "worker threads")->check(CLI::Range(1, 256));
  cmd->add_option("--shard", c->shard, "K/M: only the sets whose number is K mod M");
  cmd->add_option("--limit", c->opt.limit, "at most N sets of the shard")->check(CLI::NonNegativeNumber);
  cmd->add_option("--chunk", c->opt.chunk, "sets per resumable chunk")->check(CLI::Range(1, 10000000));
  cmd->add_option("--rtol", c->tol, "IDAS rtol, atol rtol times the model's size (default 3e-7: within 3e-5 mm of the closed form)")
      ->check(CLI::PositiveNumber);
  addOldSpelling(cmd, "--tol", "--rtol", c->tol)->check(CLI::PositiveNumber);
  cmd->add_flag("--keep-chunks", c->opt.keep_chunks, "keep the chunk files after joining them");
  cmd->add_flag("!--no-progress", c->opt.progress, "no progress bar");
  cmd->callback([c] { runDataset(*c); });
}

}  // namespace mechsynth::apps
