// What the command-line tests share: `mechsynth ARGS` run through the
// shell with its exit code, stdout and stderr, and the CSV and JSON files
// it writes read back.
#pragma once

#include <doctest/doctest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace mechsynth::testing {

inline const std::string kBin = MECHSYNTH_BINARY;
inline const std::string kExamples = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/";

struct CliRun {
  int code;  ///< the exit code; 128 + the signal if a signal ended it
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// `mechsynth ARGS`, its output kept in `folder` (stdout.txt, stderr.txt);
/// `shell` goes before it in one bash command (limits: "ulimit -t 10; ").
inline CliRun runMechsynth(const std::string& args, const std::filesystem::path& folder,
                           const std::string& shell = "") {
  const std::filesystem::path out = folder / "stdout.txt", err = folder / "stderr.txt";
  const std::string inner = shell + "exec " + kBin + " " + args + " >" + out.string() + " 2>" + err.string();
  const std::string cmd = shell.empty() ? kBin + " " + args + " >" + out.string() + " 2>" + err.string()
                                        : "bash -c '" + inner + "'";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), slurp(out), slurp(err)};
}

/// A CSV file's columns by their header's names.
struct Csv {
  std::map<std::string, std::vector<double>> col;
  const std::vector<double>& operator[](const std::string& c) const {
    const auto it = col.find(c);
    REQUIRE_MESSAGE(it != col.end(), "no column " << c);
    return it->second;
  }
};

inline Csv readCsv(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  Csv csv;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    size_t k = 0;
    for (std::string c; std::getline(ls, c, ','); ++k) csv.col[names.at(k)].push_back(std::stod(c));
  }
  return csv;
}

inline nlohmann::json readJson(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

}  // namespace mechsynth::testing
