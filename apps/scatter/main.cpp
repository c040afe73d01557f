// scatter: the command line of the collision service (docs/interface.md). Parses with CLI11,
// calls io and core, and maps every error to the contract's exit status and one line on
// standard error: 2 for bad input (scene errors and usage errors), 1 for a failure after the
// run started. Nothing escapes main(): every exception becomes a message.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <limits>
#include <string>

#include "apps/scatter/commands.h"
#include "io/scene.h"

namespace {

int run(int argc, char** argv) {
  using namespace scatter::app;
  CLI::App app{"scatter: rigid-body collision service (J. W. Purvis's submunition collision model)",
               "scatter"};
  app.require_subcommand(1);

  SimulateOptions sim;
  CLI::App* simulate = app.add_subcommand("simulate",
                                          "Run a scene and write DIR/trajectory.csv, "
                                          "DIR/collisions.csv and DIR/summary.json");
  simulate->add_option("scene", sim.scene, "Scene file (JSON)")->required();
  simulate->add_option("--out", sim.out, "Output directory DIR")->required();
  simulate->add_option("--picture", sim.picture, "Also write an SVG picture of the x-z paths");
  simulate->add_flag("--quiet", sim.quiet, "No progress bar");
  simulate
      ->add_option("--max-sweeps", sim.maxSweeps,
                   "Bound on the sweeps of the impulse resolution loop per check (default 1000)")
      ->check(CLI::Range(1, std::numeric_limits<int>::max()));
  simulate->add_option("--threads", sim.threads,
                   "Threads for the collision checks and the bodies' motion (default 1, 0: "
                   "every core); results are the same for any count")
      ->check(CLI::Range(0, 1024));

  CollideOptions col;
  CLI::App* collide = app.add_subcommand(
      "collide", "Resolve the contacts at the initial poses and print one JSON object");
  collide->add_option("scene", col.scene, "Scene file (JSON)")->required();
  collide
      ->add_option("--max-sweeps", col.maxSweeps,
                   "Bound on the sweeps of the impulse resolution loop (default 1000)")
      ->check(CLI::Range(1, std::numeric_limits<int>::max()));
  collide->add_option("--threads", col.threads,
                   "Threads for the collision checks (default 1, 0: every core); results are "
                   "the same for any count")
      ->check(CLI::Range(0, 1024));

  ImportOptions imp;
  double chainTolerance = 0.0;
  CLI::App* import = app.add_subcommand(
      "import", "Describe a mesh (any format assimp reads) as a body: one JSON object");
  import->add_option("mesh", imp.mesh, "Mesh file")->required();
  import->add_option("--scale", imp.scale, "Scale factor to metres (default 1)");
  import->add_option("--density", imp.density, "Density, kg/m^3 (default 1)");
  CLI::Option* chainOption = import->add_option(
      "--chain-tolerance", chainTolerance,
      "Also derive the sphere chain of a mesh of revolution to this side deviation, m");
  import->add_option("--chain-out", imp.chainOut,
                     "Write that chain as a scene geometry object (JSON) to this file");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    reportError(std::string(e.what()) + " (run scatter --help)");
    return kExitBadInput;
  }

  if (simulate->parsed()) return scatter::app::simulate(sim);
  if (collide->parsed()) return scatter::app::collide(col);
  if (import->parsed()) {
    if (chainOption->count() > 0) imp.chainTolerance = chainTolerance;
    return scatter::app::importMesh(imp);
  }
  reportError("no command given (run scatter --help)");
  return kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const scatter::io::InputError& e) {
    scatter::app::reportError(e.what());
    return scatter::app::kExitBadInput;
  } catch (const std::exception& e) {
    scatter::app::reportError(e.what());
    return scatter::app::kExitRunFailed;
  } catch (...) {
    scatter::app::reportError("unknown error");
    return scatter::app::kExitRunFailed;
  }
}
