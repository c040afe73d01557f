#include "apps/scatter/commands.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include "apps/scatter/progress_bar.h"
#include "core/broadphase.h"
#include "core/collision_service.h"
#include "core/host_integrator.h"
#include "core/simulation.h"
#include "io/json_output.h"
#include "io/number_format.h"
#include "io/output_writers.h"
#include "io/scene.h"
#include "io/trajectory_svg.h"

namespace scatter::app {
namespace {

// Hands every callback of a run to several observers, in order.
class ObserverFanOut final : public SimulationObserver {
 public:
  void add(SimulationObserver* o) {
    if (o) observers_.push_back(o);
  }
  void onOutput(double t, std::span<const BodyState> s) override {
    for (auto* o : observers_) o->onOutput(t, s);
  }
  void onCollisions(double t, const CollisionReport& r) override {
    for (auto* o : observers_) o->onCollisions(t, r);
  }
  void onProgress(std::int64_t step, std::int64_t steps) override {
    for (auto* o : observers_) o->onProgress(step, steps);
  }

 private:
  std::vector<SimulationObserver*> observers_;
};

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

CollisionSettings collisionSettings(const io::Scene& scene, int maxSweeps, int threads) {
  CollisionSettings settings;
  settings.restitution = scene.restitution;
  settings.maxSweeps = maxSweeps;
  settings.threads = threads;
  return settings;
}

// The limits a finished run ran into, one line each on standard error (also in summary.json):
// pairs that could tunnel between checks, a resolution loop that hit its bound, spin too fast
// for the attitude integrator's substeps.
void reportWarnings(const io::Scene& scene, const std::string& sceneFile, const SimulationResult& r,
                    int maxSweeps) {
  const TimeStepSafetyStats& s = r.timeStepSafety;
  auto name = [&](BodyId id) { return "\"" + scene.bodies[static_cast<std::size_t>(id)].name + "\""; };
  auto warn = [&](const std::string& what) {
    std::fprintf(stderr, "scatter: warning: %s: %s\n", sceneFile.c_str(), what.c_str());
  };
  if (s.hasFirstRisk && !scene.continuousCollision)
    warn(std::to_string(s.stepsAtRisk) + " steps had pairs at risk of tunnelling (first at t = " +
         io::formatDouble(s.firstRiskTime) + " s: bodies " + name(s.firstRiskBodyA) + " and " +
         name(s.firstRiskBodyB) + " can close by " + io::formatDouble(s.firstRiskTravel) +
         " m in a step against a thickness of " + io::formatDouble(s.firstRiskThickness) +
         " m); use a smaller time_step or set \"continuous_collision\": true");
  if (s.impactLimitSteps > 0)
    warn(std::to_string(s.impactLimitSteps) + " steps used up the continuous check's " +
         std::to_string(kMaxImpactsPerStep) + " impact times; use a smaller time_step");
  if (r.sweepLimitHits > 0)
    warn(std::to_string(r.sweepLimitHits) + " collision checks hit the resolution loop's bound (" +
         std::to_string(maxSweeps) + " sweeps): some contacts may still approach");
  if (s.substepLimitHits > 0)
    warn("spin too fast for the time step: |w| dt up to " + io::formatDouble(s.maxRotationPerStep) +
         " rad in a step needs more than " + std::to_string(kMaxSubsteps) +
         " attitude substeps (" + std::to_string(s.substepLimitHits) +
         " body steps less accurate); use a smaller time_step");
}

// A crowd of bodies at one place, or a scene crowded beyond any physical packing
// (core/broadphase.h), is the scene's fault: it is reported as bad input, at the first body
// of the crowd or at `bodies`, as the scene reader reports a bad key.
int reportCoincidentBodies(const io::Scene& scene, const std::string& sceneFile,
                           const CoincidentBodiesError& e) {
  const auto nameOf = [&](BodyId id) {
    return id >= 0 && id < static_cast<BodyId>(scene.bodies.size())
               ? scene.bodies[static_cast<std::size_t>(id)].name
               : std::to_string(id);
  };
  const io::InputError error(
      sceneFile, "bodies[" + std::to_string(e.firstBody) + "].position", nameOf(e.firstBody),
      std::to_string(e.count) + " bodies, this one and " + quoted(nameOf(e.secondBody)) +
          " among them, have one bounding-sphere centre (" + io::formatDouble(e.center.x()) +
          ", " + io::formatDouble(e.center.y()) + ", " + io::formatDouble(e.center.z()) +
          "): every pair of them would be a contact. Bodies must not lie on top of one another "
          "(a body without \"position\" is at the origin)");
  reportError(error.what());
  return kExitBadInput;
}

int reportCrowdedScene(const std::string& sceneFile, const std::exception& e) {
  const io::InputError error(sceneFile, "bodies", "", e.what());
  reportError(error.what());
  return kExitBadInput;
}

// Runs `step` (the collision checks of a command); a crowded scene it meets is reported as
// above and its exit status returned, else nothing.
template <class Step>
std::optional<int> refusingCrowds(const io::Scene& scene, const std::string& sceneFile,
                                  Step&& step) {
  try {
    step();
  } catch (const CoincidentBodiesError& e) {
    return reportCoincidentBodies(scene, sceneFile, e);
  } catch (const CrowdedSceneError& e) {
    return reportCrowdedScene(sceneFile, e);
  } catch (const TooManyContactsError& e) {
    return reportCrowdedScene(sceneFile, e);
  }
  return std::nullopt;
}

}  // namespace

void reportError(const std::string& message) {
  std::string line;
  for (char c : message) {
    if (c == '\n') {
      line += "; ";
    } else if (c != '\r') {
      line += c;
    }
  }
  std::fprintf(stderr, "scatter: %s\n", line.c_str());
}

int simulate(const SimulateOptions& options) {
  const io::Scene scene = io::readScene(options.scene);
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!options.picture.empty() && fs::is_directory(options.picture, ec)) {
    reportError(options.picture + ": --picture is a directory, not a file name");
    return kExitBadInput;
  }

  CollisionService service(collisionSettings(scene, options.maxSweeps, options.threads));
  io::registerBodies(scene, service);

  std::unique_ptr<io::RunOutputs> outputs;
  try {
    outputs = std::make_unique<io::RunOutputs>(scene, options.out);
  } catch (const io::OutputError& e) {
    reportError(std::string("--out ") + e.what());
    return kExitBadInput;
  }
  std::unique_ptr<io::TrajectoryPicture> picture;
  if (!options.picture.empty())
    picture = std::make_unique<io::TrajectoryPicture>(scene, scene.duration);
  const bool showProgress = ProgressBar::wanted(options.quiet);
  ProgressBar progress(showProgress);
  ObserverFanOut observers;
  observers.add(outputs.get());
  observers.add(picture.get());
  observers.add(&progress);

  SimulationSettings settings;
  settings.duration = scene.duration;
  settings.timeStep = scene.timeStep;
  settings.outputInterval = scene.outputInterval;
  settings.gravity = scene.gravity;
  settings.continuousCollision = scene.continuousCollision;
  SimulationResult result;
  try {
    const std::optional<int> refused = refusingCrowds(scene, options.scene, [&] {
      result = runSimulation(service, io::initialStates(scene), settings, observers);
    });
    if (refused) {
      progress.finish();
      return *refused;
    }
  } catch (const SimulationError& e) {
    progress.finish();
    const std::string body = e.body >= 0 && e.body < static_cast<int>(scene.bodies.size())
                                 ? "body " + quoted(scene.bodies[e.body].name)
                                 : "body " + std::to_string(e.body);
    reportError(options.scene + ": run failed at t = " + io::formatDouble(e.time) + " s: " + body +
                ": " + e.what() + " (no outputs written)");
    return kExitRunFailed;
  }
  progress.finish();
  outputs->commit(result);
  if (picture) io::writeFileAtomically(options.picture, picture->svg());
  reportWarnings(scene, options.scene, result, options.maxSweeps);
  if (showProgress)
    std::fprintf(stderr, "scatter: wrote %s (%lld steps, %lld impulses)\n", options.out.c_str(),
                 static_cast<long long>(result.steps), static_cast<long long>(result.impulses));
  return kExitOk;
}

int collide(const CollideOptions& options) {
  const io::Scene scene = io::readScene(options.scene);
  OwningCollisionService service(collisionSettings(scene, options.maxSweeps, options.threads));
  for (const io::SceneBody& b : scene.bodies) service.addBody(b.shape, b.mass, b.initial);
  const std::vector<BodyState> before = service.states();
  CollisionReport report;
  if (const std::optional<int> refused =
          refusingCrowds(scene, options.scene, [&] { report = service.collide(); }))
    return *refused;
  for (std::size_t i = 0; i < service.states().size(); ++i) {
    const BodyState& s = service.states()[i];
    if (!s.velocityInertial.allFinite() || !s.omegaBody.allFinite()) {
      reportError(options.scene + ": collide: body " + quoted(scene.bodies[i].name) +
                  ": velocity became non-finite");
      return kExitRunFailed;
    }
  }
  std::cout << io::collideText(scene, service.service(), before, service.states(), report);
  std::cout.flush();
  if (!std::cout) {
    reportError("collide: cannot write to standard output");
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace scatter::app
