// `mechsynth compare [--network NET]... [--cases N] [--seed S] --out DIR`: every
// method on the paper's protocol, with report.md, report.json, overlays of
// true and estimated trajectories and the RMSE distribution as SVG.
#include "apps/compare.hpp"
#include "apps/search_options.hpp"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "apps/compare_pictures.hpp"
#include "apps/parameter_values.hpp"
#include "apps/mpi_ranks.hpp"
#include "apps/train.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/common/atomic_file.hpp"
#include "mechsynth/common/bounded_read.hpp"
#include "mechsynth/synth/synthesis/cognates.hpp"
#include "mechsynth/synth/synthesis/model_identity.hpp"
#include "mechsynth/synth/synthesis/path_index.hpp"
#include "mechsynth/synth/synthesis/trajectory_index.hpp"
#include "mechsynth/synth/dataset/dataset.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"

namespace mechsynth::apps {

namespace {

std::string table(const std::vector<synth::MethodStats>& st, const std::string& u) {
  std::ostringstream os;
  // paths: the shapes' Chamfer distance too
  const bool chamfer = !st.empty() && !std::isnan(st.front().chamfer_median);
  // --solutions N: the distinct exact mechanisms per case
  const bool several = chamfer && std::any_of(st.begin(), st.end(), [](const auto& s) { return s.exact_found_median > 1 || s.two_or_more > 0; });
  os << "| method | RMSE median [" << u << "] | p90 | max | < 0.01 " << u << " | < 1 " << u
     << " | <= 1e-6 of size | singular | param. error median [" << u << "] | "
     << (chamfer ? "Chamfer median | Chamfer p90 | candidates complete | " : "")
     << (several ? "exact mechanisms (median) | cases with >= 2 | with cognates (median) | " : "")
     << "simulator calls (median) | ms per case (median) |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|" << (chamfer ? "---|---|---|" : "") << (several ? "---|---|---|" : "") << "\n";
  for (const auto& s : st) {
    os << "| " << s.label << " | " << formatted(s.rmse_median) << " | " << formatted(s.rmse_p90) << " | " << formatted(s.rmse_max)
       << " | " << formatted(100 * s.under_001) << " % | " << formatted(100 * s.under_1) << " % | " << formatted(100 * s.under_relative)
       << " % | " << formatted(100 * s.singular) << " % | " << formatted(s.param_error_median) << " | ";
    if (chamfer)
      os << formatted(s.chamfer_median) << " | " << formatted(s.chamfer_p90) << " | "
         << (std::isnan(s.candidates_complete) ? std::string("-") : formatted(100 * s.candidates_complete) + " %") << " | ";
    if (several)
      os << formatted(s.exact_found_median) << " | " << formatted(100 * s.two_or_more) << " % | " << formatted(s.with_cognates_median) << " | ";
    os << formatted(s.calls_median) << " | " << formatted(s.ms_median) << " |\n";
  }
  return os.str();
}

}  // namespace

// The inverses the surrogate and hybrid methods start from, each checked against the model.
struct ComparedInverses {
  std::vector<surrogate::SurrogateModel> nets;
  std::vector<std::string> netLabels;
  std::vector<synth::PathIndex> indexes;
  std::vector<std::string> indexLabels;
  // a timed target's nearest-neighbour inverse: a dataset folder of the same linkage file
  std::optional<synth::DatasetReader> nearestData;
  std::optional<synth::TrajectoryIndex> nearest;
};

void loadInverses(const CompareJob& job, const multibody::Model& model, ComparedInverses& v) {
  namespace fs = std::filesystem;
  for (const auto& n : job.networks) {
    try {
      v.nets.push_back(surrogate::loadModel(n));
      synth::requireNetworkFor(v.nets.back(), model);
    } catch (const std::exception& e) {
      throw ExitError(2, e.what());
    }
    v.netLabels.push_back(fs::path(n).stem().string());
  }
  for (const auto& n : job.indexes) {
    try {
      v.indexes.push_back(synth::loadPathIndex(n));
      synth::requireIndexFor(v.indexes.back(), model);
    } catch (const std::exception& e) {
      throw ExitError(2, e.what());
    }
    if (job.timing != "free") throw ExitError(2, n + ": a path index serves paths without timing (--timing free)");
    v.indexLabels.push_back(fs::path(n).stem().string());
  }
  if (!job.nearest.empty()) {
    if (job.timing == "free") throw ExitError(2, "--nearest serves timed cases; a path's index is --index");
    try {
      v.nearestData.emplace(std::vector<std::string>{job.nearest});
    } catch (const std::exception& e) {
      throw ExitError(2, e.what());
    }
    if (!job.model.empty() &&
        !v.nearestData->madeFrom(common::readFileBounded(job.model, common::kLinkageFileBudget, "linkage file")))
      throw ExitError(2, job.nearest + ": made from another linkage file than " + job.model);
    v.nearest.emplace(*v.nearestData, v.nearestData->parameterNames());
  }
}

// The methods by name, a surrogate and a hybrid per inverse that serves the cases' kind.
std::vector<synth::ComparedMethod> methodsOf(const CompareJob& job, ComparedInverses& v) {
  namespace fs = std::filesystem;
  std::vector<synth::ComparedMethod> methods;
  for (const auto& name : job.methods) {
    synth::Method m;
    try {
      m = synth::parseMethod(name);
    } catch (const std::invalid_argument& e) {
      throw ExitError(2, e.what());
    }
    if (m == synth::Method::Surrogate || m == synth::Method::Hybrid) {
      // a path network for untimed cases, a trajectory network for timed ones; a path index beside them
      for (size_t k = 0; k < v.nets.size(); ++k)
        if (v.nets[k].path.has_value() == (job.timing == "free")) methods.push_back({name + " " + v.netLabels[k], m, &v.nets[k]});
      for (size_t k = 0; k < v.indexes.size(); ++k) methods.push_back({name + " " + v.indexLabels[k], m, nullptr, &v.indexes[k]});
      if (v.nearest)
        methods.push_back({name + " nearest " + fs::path(job.nearest).filename().string(), m, nullptr, nullptr, &*v.nearest});
    } else {
      methods.push_back({name, m, nullptr});
    }
  }
  if (methods.empty() && job.sweep.data.empty())
    throw ExitError(2, job.timing == "free" ? "no method to compare (untimed cases: local, derivative-free, global, or "
                                              "surrogate and hybrid with a path network of `mechsynth train-paths`)"
                                            : "no method to compare (surrogate and hybrid need --network)");
  return methods;
}

// report.json: the options, each method's statistics, each case's results, the sweep.
nlohmann::json reportJson(const CompareJob& job, const synth::ComparisonOptions& opt,
                          const std::vector<synth::MethodStats>& stats, const std::vector<synth::CaseResult>& cases,
                          const std::vector<synth::ComparedMethod>& methods, const std::vector<SweepPoint>& sweep,
                          const std::vector<SweepSummary>& sweepSums) {
  nlohmann::json j;
  j["timing"] = job.timing, j["points"] = opt.free_points;
  j["noise"] = opt.noise, j["noise_relative"] = opt.noise_relative, j["require"] = job.require;
  j["cases"] = job.opt.cases, j["seed"] = job.opt.seed, j["protocol"] =
      "uniform random parameter sets in the model's ranges that complete the motion; every method on every case; "
      "RMSE = sqrt(mean_k |E_k - Ehat_k|^2) of the estimate's simulated trajectory";
  for (const auto& s : stats)
    j["methods"][s.label] = {{"rmse_median_mm", s.rmse_median}, {"rmse_p90_mm", s.rmse_p90},   {"rmse_max_mm", s.rmse_max},
                             {"share_under_0.01mm", s.under_001}, {"share_under_1mm", s.under_1},
                             {"share_under_1e-6_of_size", s.under_relative}, {"share_singular", s.singular},
                             {"param_error_median_mm", s.param_error_median}, {"simulator_calls_median", s.calls_median},
                             {"ms_median", s.ms_median}, {"ms_mean", s.ms_mean}};
  for (const auto& s : stats)
    if (!std::isnan(s.chamfer_median))
      j["methods"][s.label]["chamfer_median"] = s.chamfer_median, j["methods"][s.label]["chamfer_p90"] = s.chamfer_p90;
  for (const auto& s : stats)
    if (!std::isnan(s.candidates_complete)) j["methods"][s.label]["share_of_candidates_complete"] = s.candidates_complete;
  for (const auto& s : stats)
    if (!std::isnan(s.exact_found_median))
      j["methods"][s.label]["exact_mechanisms_median"] = s.exact_found_median,
      j["methods"][s.label]["share_with_two_or_more_exact"] = s.two_or_more,
      j["methods"][s.label]["exact_with_cognates_median"] = s.with_cognates_median;
  for (size_t i = 0; i < cases.size(); ++i) {
    nlohmann::json c{{"truth", cases[i].truth}, {"size_mm", cases[i].size}};
    if (cases[i].twin) c["timed_cognate"] = *cases[i].twin;
    for (size_t m = 0; m < methods.size(); ++m) {
      const auto& r = cases[i].result[m];
      c["results"][methods[m].label] = {{"parameters", r.parameters}, {"rmse_mm", r.rmse}, {"singular", r.singular},
                                        {"simulator_calls", r.simulator_calls}, {"wall_s", r.wall_s},
                                        {"termination", r.termination}, {"stop", synth::synthesisStopName(r.stop)}};
      // JSON has no infinity: a design that does not complete the cycle has no Chamfer distance
      if (r.candidates > 0) c["results"][methods[m].label]["candidates"] = {r.candidates, r.candidates_complete};
      if (m < cases[i].chamfer.size() && std::isfinite(cases[i].chamfer[m]))
        c["results"][methods[m].label]["chamfer"] = cases[i].chamfer[m];
      if (m < cases[i].exact_found.size())
        c["results"][methods[m].label]["exact_mechanisms"] = {cases[i].exact_found[m], cases[i].exact_with_cognates[m]};
      if (r.solutions.size() > 1) {
        nlohmann::json sol = nlohmann::json::array();
        for (const auto& e : r.solutions) sol.push_back({{"parameters", e.parameters}, {"rmse_mm", e.rmse}, {"singular", e.singular}});
        c["results"][methods[m].label]["solutions"] = sol;
      }
    }
    j["per_case"].push_back(c);
  }
  for (const auto& p : sweep)
    j["lambda_sweep"].push_back({{"lambda", p.lambda}, {"seed", p.seed}, {"network", p.network},
                                 {"val_rmse_mean_mm", p.val_rmse_mean}, {"val_rmse_median_mm", p.val_rmse_median},
                                 {"cases_rmse_median_mm", p.cases_rmse_median}, {"cases_rmse_p90_mm", p.cases_rmse_p90}});
  for (const auto& s : sweepSums) {
    auto spread = [](const SweepSummary::Spread& v) {
      return nlohmann::json{{"mean", v.mean}, {"sd", v.sd}, {"min", v.min}, {"max", v.max}};
    };
    j["lambda_summary"].push_back({{"lambda", s.lambda}, {"networks", s.networks},
                                   {"val_rmse_median_mm", spread(s.val_rmse_median)},
                                   {"val_rmse_mean_mm", spread(s.val_rmse_mean)},
                                   {"cases_rmse_median_mm", spread(s.cases_rmse_median)},
                                   {"cases_rmse_p90_mm", spread(s.cases_rmse_p90)}});
  }
  return j;
}

// The report's section on the network alone against lambda.
void sweepSection(std::ostringstream& md, const CompareJob& job, const multibody::Model& model,
                  const std::vector<SweepPoint>& sweep, const std::vector<SweepSummary>& sweepSums) {
  {
    const int seeds = job.sweep.seeds;
    md << "## The network alone against lambda\n\n" << sweep.size() << " networks on the same data, "
       << job.sweep.epochs << " epochs each, "
       << (seeds > 1 ? std::to_string(seeds) + " seeds per lambda (" + std::to_string(job.sweep.seed) + " to " +
                           std::to_string(job.sweep.seed + static_cast<uint64_t>(seeds) - 1) + ": first weights and batches)"
                     : "seed " + std::to_string(job.sweep.seed))
       << ". Trajectory RMSE [" << model.lengthUnit() << "] on the validation subset (last epoch) and on the cases above"
       << (seeds > 1 ? ": mean ± standard deviation over the seeds, and the range" : "") << ".\n\n"
       << "| lambda | validation median | validation mean | cases median | cases median range | cases p90 |\n"
          "|---|---|---|---|---|---|\n";
    auto pm = [&](const SweepSummary::Spread& v) { return formatted(v.mean) + (seeds > 1 ? " ± " + formatted(v.sd, 2) : std::string()); };
    const SweepSummary* best = &sweepSums.front();
    for (const auto& s : sweepSums) {
      md << "| " << s.lambda << " | " << pm(s.val_rmse_median) << " | " << pm(s.val_rmse_mean) << " | "
         << pm(s.cases_rmse_median) << " | " << formatted(s.cases_rmse_median.min) << " – " << formatted(s.cases_rmse_median.max)
         << " | " << pm(s.cases_rmse_p90) << " |\n";
      if (s.cases_rmse_median.mean < best->cases_rmse_median.mean) best = &s;
    }
    md << "\nLowest median on the cases" << (seeds > 1 ? " (mean over the seeds)" : "") << ": **lambda = " << best->lambda
       << "** (" << pm(best->cases_rmse_median) << " " << model.lengthUnit() << ").";
    if (seeds > 1) {
      // is the best lambda set apart from the others by more than the seeds' spread?
      int within = 0;
      for (const auto& s : sweepSums)
        if (&s != best && s.cases_rmse_median.mean - s.cases_rmse_median.sd <= best->cases_rmse_median.mean + best->cases_rmse_median.sd)
          ++within;
      md << " " << within << " of the other " << sweepSums.size() - 1
         << " lambdas lie within one standard deviation of it (their bars overlap).";
    }
    md << "\n\n![RMSE against lambda](lambda_sweep.svg)\n\n";
  }
}

// The networks by median RMSE, the best named, and the paper's claim
// (lambda 0.3 beats 0 and 0.9) checked where its three networks are here.
void networksByRmse(std::ostringstream& md, const std::vector<synth::MethodStats>& stats, const std::string& unit) {
  std::vector<std::pair<double, std::string>> surrogates;
  for (const auto& s : stats)
    if (s.label.rfind("surrogate ", 0) == 0) surrogates.emplace_back(s.rmse_median, s.label.substr(10));
  if (surrogates.size() > 1) {
    std::sort(surrogates.begin(), surrogates.end());
    md << "Networks by median RMSE:";
    for (const auto& [v, n] : surrogates) md << " " << n << " (" << formatted(v) << " " << unit << ")";
    md << ". Best: **" << surrogates.front().second << "**.";
    // the paper's claim, where its three networks are here
    std::map<std::string, double> by;
    for (const auto& [v, n] : surrogates) by[n] = v;
    if (by.count("lambda0") && by.count("lambda0.3") && by.count("lambda0.9")) {
      const bool beats = by["lambda0.3"] < by["lambda0"] && by["lambda0.3"] < by["lambda0.9"];
      md << " The paper finds lambda = 0.3 best of 0, 0.3 and 0.9: " << (beats ? "**holds** here" : "**does not hold** here")
         << " (median " << formatted(by["lambda0.3"]) << " " << unit << " against " << formatted(by["lambda0"]) << " " << unit << " at 0 and "
         << formatted(by["lambda0.9"]) << " " << unit << " at 0.9).";
    }
    md << "\n\n";
  }
}

std::string runCompare(const CompareJob& job) {
  namespace fs = std::filesystem;
  requireValidSearch(job.opt.solver);
  const multibody::Model model = job.model.empty() ? synth::paperFourBar() : multibody::loadLinkage(job.model);
  ComparedInverses inv;
  loadInverses(job, model, inv);
  std::vector<synth::ComparedMethod> methods = methodsOf(job, inv);
  // the sweep's networks, scored alone, after the other methods
  const size_t shown = methods.size();  // the methods drawn in the distribution and overlays
  std::vector<SweepPoint> sweep;
  std::vector<surrogate::SurrogateModel> sweepNets;
  if (!job.sweep.data.empty()) {
    sweep = trainSweep(job.sweep);
    for (const auto& p : sweep) sweepNets.push_back(surrogate::loadModel(p.network));
    for (size_t k = 0; k < sweep.size(); ++k)
      methods.push_back({"surrogate sweep " + fs::path(sweep[k].network).stem().string(), synth::Method::Surrogate, &sweepNets[k]});
  }
  fs::create_directories(job.out);
  synth::ComparisonOptions opt = job.opt;
  if (job.timing == "free" && opt.free_points <= 0) opt.free_points = 10;
  if (job.timing != "free") opt.free_points = 0;
  opt.requirements = requirementsOf(job.require);
  opt.ranks = &worldRanks();  // under mpirun the ranks share the cases; rank 0 writes the report
  const auto cases = synth::runComparison(model, methods, opt);
  if (!worldRanks().root()) return {};

  std::vector<synth::MethodStats> stats;
  std::vector<std::string> labels;
  for (size_t m = 0; m < methods.size(); ++m) stats.push_back(synth::summarise(cases, m, methods[m].label)), labels.push_back(methods[m].label);
  for (size_t k = 0; k < sweep.size(); ++k)
    sweep[k].cases_rmse_median = stats[shown + k].rmse_median, sweep[k].cases_rmse_p90 = stats[shown + k].rmse_p90;
  stats.resize(shown), labels.resize(shown);
  const std::string tab = table(stats, model.lengthUnit());

  const auto sweepSums = summariseSweep(sweep);
  const nlohmann::json j = reportJson(job, opt, stats, cases, methods, sweep, sweepSums);
  if (!sweep.empty()) common::writeFileAtomically((fs::path(job.out) / "lambda_sweep.svg").string(), sweepSvg(sweep, model.lengthUnit()));
  common::writeFileAtomically((fs::path(job.out) / "report.json").string(), j.dump(1) + "\n");
  common::writeFileAtomically((fs::path(job.out) / "rmse_distribution.svg").string(), distribution(cases, labels, model.lengthUnit()));

  const std::vector<std::string> overlayFiles = writeOverlays(job, model, opt, methods, shown, cases);
  const std::string solutionsFile = drawSolutions(model, methods, cases, job.out, job.view);

  // which lambda is best, from the networks' labels (the paper: 0.3, then 0.9; 0 fails)
  std::ostringstream md;
  md << "# mechsynth comparison\n\n" << cases.size() << " random non-singular cases (seed " << job.opt.seed
     << ") of " << (job.model.empty() ? "the reference four-bar" : job.model)
     << "; every method on every case; the estimate is simulated and compared with the true trajectory.\n\n"
     << tab << "\nRMSE = sqrt(mean_k |E_k − Ê_k|²) over "
     << (opt.free_points > 0 ? "each path's " + std::to_string(opt.free_points) + " points"
                             : "the " + std::to_string(model.span().samples) + " instants")
     << "; a singular estimate scores the points it "
        "reached plus a penalty per point it did not. Times are per case on one thread ("
     << job.opt.threads << " cases at a time).\n\n";
  if (!job.require.empty()) {
    md << "Every method's search imposed:";
    for (const auto& w : job.require) md << " `" << w << "`";
    md << " (as `synth --require`).\n\n";
  }
  networksByRmse(md, stats, model.lengthUnit());
  if (!sweep.empty()) sweepSection(md, job, model, sweep, sweepSums);
  md << "![RMSE distribution](rmse_distribution.svg)\n\n";
  for (const auto& f : overlayFiles) md << "![" << f << "](" << f << ")\n";
  if (job.view && !overlayFiles.empty()) {
    md << "\nThe same cases moving, every method's mechanism beside the true one:";
    for (const auto& f : overlayFiles) {
      const std::string page = fs::path(f).replace_extension(".html").string();
      md << " [" << page << "](" << page << ")";
    }
    md << "\n";
  }
  if (!solutionsFile.empty())
    md << "\nOne case's distinct exact mechanisms, each with its cognates (dashed): the inverse problem's several "
          "answers" << (job.view ? " (moving side by side: [" + solutionsFile + ".html](" + solutionsFile + ".html))" : "")
       << ".\n\n![" << solutionsFile << ".svg](" << solutionsFile << ".svg)\n";
  common::writeFileAtomically((fs::path(job.out) / "report.md").string(), md.str());
  return tab;
}

void addCompareCommand(CLI::App& app) {
  auto c = std::make_shared<CompareJob>();
  auto* cmd = app.add_subcommand("compare", "every synthesis method on random cases: the paper's evaluation protocol");
  cmd->add_option("model", c->model, "linkage file (default: the built-in reference four-bar)");
  addOldSpelling(cmd, "--model", "the positional MODEL", c->model);
  cmd->add_option("--network", c->networks, "trained network (repeatable; labelled by its file name)");
  cmd->add_option("--index", c->indexes, "path index of `mechsynth index-paths` (repeatable; labelled by its file name): "
                                         "surrogate and hybrid from its nearest designs");
  cmd->add_option("--nearest", c->nearest, "dataset folder of `mechsynth dataset` from the same linkage file: timed "
                                         "cases' surrogate and hybrid from its nearest sets (--candidates of them)");
  cmd->add_option("--methods", c->methods, "methods to run")->delimiter(',');
  cmd->add_option("--cases", c->opt.cases, "random cases")->check(CLI::Range(1, 1000000));
  cmd->add_option("--seed", c->opt.seed, "seed of the cases");
  cmd->add_option("--threads", c->opt.threads, "cases run at a time")->check(CLI::Range(1, 256));
  addSearchOptions(cmd, c->opt.solver);
  addRequireOption(cmd, c->require);
  cmd->add_option("--overlays", c->overlays, "cases drawn as overlays")->check(CLI::Range(0, 1000));
  cmd->add_flag("--view", c->view, "also each drawn case (and the several solutions') as an animated page, case_N.html: "
                "every method's mechanism beside the true one (see mechsynth view)");
  cmd->add_option("--out", c->out, "report folder");
  cmd->add_option("--timing", c->timing,
                  "given (timed trajectories) or free (untimed paths: --points at random instants of a random valid "
                  "mechanism, fitted with free timing)")
      ->check(CLI::IsMember({"given", "free"}));
  cmd->add_option("--points", c->opt.free_points, "points per untimed case (default 10)")->check(CLI::Range(3, 100000));
  cmd->add_option_function<std::string>(
         "--noise",
         [c](const std::string& v) {
           std::string n = v;
           c->opt.noise_relative = !n.empty() && n.back() == '%';
           if (c->opt.noise_relative) n.pop_back();
           const double x = parseNumber(n, "--noise (a length or a percentage: 0.05, 0.5%)");
           if (x < 0) throw ExitError(2, "--noise " + v + ": a standard deviation is not negative");
           c->opt.noise = c->opt.noise_relative ? x / 100 : x;
         },
         "Gaussian noise on every target point's x and y: a standard deviation in the model's length unit, or "
         "with % in percent of the target's size (its RMS radius)");
  cmd->add_flag("!--no-progress", c->opt.progress, "no progress bar");
  cmd->add_option("--lambda-sweep", c->sweep.data, "dataset folders: train (or take) one network per lambda and "
                                                   "add the curve of RMSE against lambda");
  cmd->add_option("--sweep-lambdas", c->sweep.lambdas, "the sweep's lambdas")->delimiter(',')->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--sweep-epochs", c->sweep.epochs, "epochs per sweep network")->check(CLI::Range(1, 100000));
  cmd->add_option("--sweep-seeds", c->sweep.seeds, "networks per lambda, of seeds 1, 2, ... (mean and spread reported)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--sweep-dir", c->sweep.dir, "folder of the sweep's networks (default: OUT/sweep)");
  cmd->callback([c] {
    if (c->sweep.dir.empty()) c->sweep.dir = (std::filesystem::path(c->out) / "sweep").string();
    c->sweep.threads = c->opt.threads, c->sweep.progress = c->opt.progress;
    const std::string table = runCompare(*c);
    if (worldRanks().root()) std::cout << table << "report: " << (std::filesystem::path(c->out) / "report.md").string() << "\n";
  });
}

}  // namespace mechsynth::apps
