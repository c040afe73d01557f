// The subcommands of the scatter executable (docs/interface.md, "Commands"). Each returns the
// process exit status: 0 success, 1 a failure after the run started, 2 bad input. Bad input
// is thrown as io::InputError and mapped to 2 by main().
#pragma once

#include <optional>
#include <string>

namespace scatter::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;
inline constexpr int kExitBadInput = 2;

// Prints "scatter: <message>" as one line on standard error (newlines in `message` become
// "; ").
void reportError(const std::string& message);

struct SimulateOptions {
  std::string scene;
  std::string out;
  std::string picture;  // empty: none
  bool quiet = false;
  int maxSweeps = 1000;
  int threads = 1;  // CollisionSettings::threads; 0: every core
};
int simulate(const SimulateOptions& options);

struct CollideOptions {
  std::string scene;
  int maxSweeps = 1000;
  int threads = 1;
};
int collide(const CollideOptions& options);

struct ImportOptions {
  std::string mesh;
  double scale = 1.0;
  double density = 1.0;  // kg/m^3; mass and inertia are reported for it
  std::optional<double> chainTolerance;  // m: also derive the sphere chain of a mesh of revolution
  std::string chainOut;                  // write that chain as a scene geometry object
};
int importMesh(const ImportOptions& options);

}  // namespace scatter::app
