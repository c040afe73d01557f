// The scene file of docs/interface.md, read and validated at the boundary.
//
// Every bad input (docs/interface.md, "Errors") throws InputError, whose message is one line:
//   <file>: <key> (body "<name>"): <what is wrong>
// where <key> is the JSON path (`bodies[1].geometry.radius`) and the body part appears once the
// body's name is known. Unknown keys are ignored (the contract is extended, never broken), but
// every known key is type-checked, and no number anywhere in the file may be NaN or infinite.
//
// Body frame and c.g. (docs/interface.md says sphere-chain x values are "from the c.g."):
// - with `mass` and `inertia`, the geometry's x values are taken as given: relative to the c.g.
//   stated by `position`;
// - with `density`, mass and inertia follow from the geometry (sphere: exact sphere formulas;
//   sphere_chain: the union of its spheres, chainMassProperties; revolution: the true profile,
//   revolutionMassProperties, not its chain), the body origin is moved to the computed
//   centroid (every chain x is shifted by -centroidX), and `position` places that centroid.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/body_state.h"
#include "core/collision_service.h"
#include "core/mass_properties.h"
#include "core/shape.h"

namespace scatter::io {

// Bad input: exit status 2 in the CLI. what() is the one-line message described above; the
// parts are kept for callers that want them.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string key, std::string body, std::string problem);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }    // empty for whole-file problems
  const std::string& body() const { return body_; }  // empty when not known
  const std::string& problem() const { return problem_; }

 private:
  std::string file_, key_, body_, problem_;
};

struct SceneBody {
  std::string name;
  std::string geometryType;  // "sphere", "sphere_chain" or "revolution"
  std::shared_ptr<const Shape> shape;
  MassProperties mass;
  BodyState initial;
  int sphereCount = 0;  // spheres in the chain (0 for canal and mesh models)
  // The element model answering this body's pairs: "chain", "canal" or "mesh" (after
  // "model": "auto" has chosen), and for a canal its side deviation from the profile, m.
  std::string model;
  std::optional<double> canalDeviation;
  // Revolution bodies only: the achieved deviation of the chain from the profile, m: over the
  // whole surface (ChainFit::maxDeviation, which includes the rim of a flat end that no chain
  // reaches) and along the side only (ChainFit::sideDeviation, what `tolerance` is held to).
  std::optional<double> chainDeviation;
  std::optional<double> chainSideDeviation;
  // Shift applied to the geometry's x values to put the body origin at the c.g. (nonzero only
  // with `density`): chain x = given x + originShiftX.
  double originShiftX = 0.0;
};

struct Scene {
  std::filesystem::path file;  // as given to readScene
  std::string name;            // `name`, or the file's stem when absent
  double duration = 0.0;       // s
  double timeStep = 0.0;       // s
  Vec3 gravity = Vec3::Zero();
  double restitution = 1.0;
  double outputInterval = 0.0;  // s; 0: every step (the default)
  // Top-level `tolerance` (m, surface deviation): the tolerance of every revolution or mesh
  // geometry that needs one and sets none of its own.
  std::optional<double> tolerance;
  std::vector<SceneBody> bodies;
};

// Reads and validates a scene file; throws InputError (never anything else for bad input).
Scene readScene(const std::filesystem::path& file);

// Parses scene text as if read from `file` (used by readScene and by tests).
Scene parseScene(const std::string& text, const std::filesystem::path& file);

// Registers the scene's bodies with `service` in scene order, so BodyId i is bodies[i].
void registerBodies(const Scene& scene, CollisionService& service);

// The bodies' initial states in scene order.
std::vector<BodyState> initialStates(const Scene& scene);

}  // namespace scatter::io
