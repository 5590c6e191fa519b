// mechsynth: synthesis of planar mechanisms. Results go to stdout or files,
// diagnostics to stderr; exit 0 success, 2 bad input or a file fault, 3 a
// numerical failure, 4 a defect of mechsynth (common/errors.hpp).
#include <exception>
#include <iostream>
#include <new>

#include "apps/commands.hpp"
#include "apps/mpi_ranks.hpp"
#include "mechsynth/common/errors.hpp"
#include "mechsynth/multibody/format/linkage_lexer.hpp"

namespace {

// An error's exit: under MPI the other ranks are ended too (one left in a
// collective would wait for ever).
int failWith(int code) {
  mechsynth::apps::abortOtherRanks(code);
  mechsynth::apps::stopRanks();
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  mechsynth::apps::startRanks(argc, argv);
  CLI::App app{"mechsynth: planar mechanism simulation and synthesis"};
  app.require_subcommand(1);
  mechsynth::apps::addSimulateCommand(app);
  mechsynth::apps::addViewCommand(app);
  mechsynth::apps::addDatasetCommand(app);
  mechsynth::apps::addTrainCommand(app);
  mechsynth::apps::addTrainPathsCommand(app);
  mechsynth::apps::addIndexPathsCommand(app);
  mechsynth::apps::addSynthCommand(app);
  mechsynth::apps::addCompareCommand(app);
  mechsynth::apps::addCognatesCommand(app);
  mechsynth::apps::addDemoCommand(app);
  mechsynth::apps::addBenchCommand(app);
  mechsynth::apps::requireWholeNumbers(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return failWith(e.get_exit_code());
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    if (code == 0) return mechsynth::apps::stopRanks(), 0;
    return failWith(2);
  } catch (const mechsynth::apps::ExitError& e) {
    std::cerr << e.what() << '\n';
    return failWith(e.code);
  } catch (const mechsynth::multibody::LinkageError& e) {
    std::cerr << e.what() << '\n';
    return failWith(2);
  } catch (const std::invalid_argument& e) {  // the input is at fault: the user can fix it
    std::cerr << "mechsynth: " << e.what() << '\n';
    return failWith(2);
  } catch (const mechsynth::common::FileError& e) {  // a file or folder: the user's to fix too
    std::cerr << "mechsynth: " << e.what() << '\n';
    return failWith(2);
  } catch (const mechsynth::common::NumericalFailure& e) {
    std::cerr << "mechsynth: numerical failure: " << e.what() << '\n';
    return failWith(3);
  } catch (const mechsynth::common::RankFailure& e) {
    std::cerr << "mechsynth: " << e.what() << '\n';
    return failWith(3);
  } catch (const std::bad_alloc&) {
    std::cerr << "mechsynth: out of memory\n";
    return failWith(3);
  } catch (const std::exception& e) {  // none of the above: a defect, not the user's input
    std::cerr << "mechsynth: internal error (a defect of mechsynth; please report it with the command): "
              << e.what() << '\n';
    return failWith(4);
  }
  // the ranks line up without spinning (MPI_Finalize's wait polls a core,
  // which rank 0 still writing its files would miss)
  mechsynth::apps::worldRanks().all(true);
  mechsynth::apps::stopRanks();
  return 0;
}
