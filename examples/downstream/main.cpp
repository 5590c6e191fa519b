// Simulates a linkage file with an installed mechsynth and prints where its
// first output point ends, its derivative in the first parameter, and the
// run's summary.
#include <cstdio>
#include <exception>

#include <mechsynth/multibody/format/linkage_format.hpp>
#include <mechsynth/multibody/integrator/simulator.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: downstream LINKAGE_FILE\n");
    return 2;
  }
  try {
    using namespace mechsynth::multibody;
    const Model model = loadLinkage(argv[1]);
    SimulatorOptions options;
    options.sensitivities = true;  // d(points)/d(parameters), from IDAS
    const SimulationResult r = Simulator(model, options).run(model.nominal());  // at the nominal values
    if (r.points.rows() == 0 || r.points.cols() < 2) {
      std::fprintf(stderr, "no output recorded: %s\n", r.summary.cause.c_str());
      return 3;
    }
    // the first output point's columns, found by its name
    const std::string first = model.points()[model.outputs().front().u()].name;
    const int x = *model.outputColumn(first);
    const auto last = r.points.rows() - 1;
    std::printf("%.17g %.17g\n", r.points(last, x), r.points(last, x + 1));
    if (model.np() > 0)
      std::fprintf(stderr, "d%s.x/d%s at the end: %.6g\n", first.c_str(), model.parameters()[0].name.c_str(),
                   r.dpoints[0](last, x));
    std::fprintf(stderr, "%s\n", r.summary.briefReport().c_str());
    return r.summary.ok() ? 0 : 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
