#include "bench/accuracy_models.h"

#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "geometry/canal_surface.h"
#include "geometry/fcl_geometry.h"
#include "geometry/revolution_profile.h"

namespace scatter::accuracy {

const char* kindName(ModelKind kind) {
  switch (kind) {
    case ModelKind::kChain: return "chain (N)";
    case ModelKind::kChainTolerance: return "chain (tolerance)";
    case ModelKind::kMesh: return "FCL mesh";
    case ModelKind::kPrimitive: return "FCL primitive";
    case ModelKind::kCanal: return "canal";
  }
  return "?";
}

namespace {

// FCL's reduction of a pair's contacts is that of fclContact (geometry/fcl_geometry.cpp): the
// normal turned round to point from B to A, one contact requested for convex shapes.
std::optional<ElementContact> primitiveContact(const fcl::CollisionGeometryd& a,
                                               const fcl::Transform3d& tfA,
                                               const fcl::CollisionGeometryd& b,
                                               const fcl::Transform3d& tfB) {
  fcl::CollisionRequestd request(1, /*enable_contact=*/true);
  fcl::CollisionResultd result;
  fcl::collide(&a, tfA, &b, tfB, request, result);
  if (result.numContacts() == 0) return std::nullopt;
  const fcl::Contactd& c = result.getContact(0);
  const bool aFirst = c.o1 == &a;
  const Vec3 normal = aFirst ? Vec3(-c.normal) : Vec3(c.normal);
  if (!c.pos.allFinite() || !(normal.squaredNorm() > 0.0)) return std::nullopt;
  ElementContact contact;
  contact.point = c.pos;
  contact.normal = normal.normalized();
  contact.depth = std::abs(c.penetration_depth);
  contact.touchingPairs = 1;
  return contact;
}

// FCL's cylinder, capsule and cone lie along their local z axis centred on their middle; the
// body axis is x. M e_z = e_x.
fcl::Transform3d primitiveTransform(const Placement& p, double centreX) {
  Mat3 zToX;
  zToX << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear() = p.rotation * zToX;
  tf.translation() = p.origin + centreX * p.axis();
  return tf;
}

Model primitiveModel(std::string name, std::shared_ptr<fcl::CollisionGeometryd> shape,
                     double centreX, double deviation) {
  shape->computeLocalAABB();
  Model m;
  m.name = std::move(name);
  m.kind = ModelKind::kPrimitive;
  m.deviation = deviation;
  m.elements = 1;
  m.contact = [shape, centreX](const ContactCase& c) {
    return primitiveContact(*shape, primitiveTransform(c.a, centreX), *shape,
                            primitiveTransform(c.b, centreX));
  };
  return m;
}

Model chainModel(std::string name, ModelKind kind, double parameter, const ChainFit& fit) {
  auto chain = std::make_shared<const SphereChain>(fit.chain);
  Model m;
  m.name = std::move(name);
  m.kind = kind;
  m.parameter = parameter;
  m.deviation = fit.sideDeviation;
  m.elements = chain->size();
  m.contact = [chain](const ContactCase& c) {
    return chainContact({chain.get(), c.a.origin, c.a.axis()},
                        {chain.get(), c.b.origin, c.b.axis()});
  };
  return m;
}

// The convex hull of the mesh as FCL's Convex (GJK/EPA through libccd): the peer a user of a
// convex body would try once the mesh-mesh test disappoints.
Model convexModel(const TriangleMesh& mesh, int n, double deviation) {
  auto vertices = std::make_shared<std::vector<Vec3>>(mesh.vertices);
  auto faces = std::make_shared<std::vector<int>>();
  for (const Eigen::Vector3i& t : mesh.triangles) faces->insert(faces->end(), {3, t(0), t(1), t(2)});
  auto shape = std::make_shared<fcl::Convexd>(vertices, static_cast<int>(mesh.triangles.size()), faces);
  shape->computeLocalAABB();
  Model m;
  m.name = "FCL convex " + std::to_string(n) + "x" + std::to_string(n);
  m.kind = ModelKind::kPrimitive;
  m.parameter = n;
  m.deviation = deviation;
  m.elements = static_cast<int>(mesh.triangles.size());
  m.contact = [shape](const ContactCase& c) {
    fcl::Transform3d tfA = fcl::Transform3d::Identity(), tfB = fcl::Transform3d::Identity();
    tfA.linear() = c.a.rotation, tfA.translation() = c.a.origin;
    tfB.linear() = c.b.rotation, tfB.translation() = c.b.origin;
    return primitiveContact(*shape, tfA, *shape, tfB);
  };
  return m;
}

}  // namespace

std::vector<Model> submunitionModels(const RevolutionBody& body, const ModelOptions& options) {
  const RevolutionProfile profile = profileOf(body);
  std::vector<Model> models;
  for (int n : options.chainCounts)
    models.push_back(chainModel("chain N=" + std::to_string(n), ModelKind::kChain, n,
                                chainFromProfile(profile, n)));
  for (double tol : options.chainTolerances) {
    char name[64];
    std::snprintf(name, sizeof name, "chain tol=%.0e", tol);
    try {
      const ChainFit fit = chainFromProfileTolerance(profile, tol);
      Model m = chainModel(name, ModelKind::kChainTolerance, tol, fit);
      m.name += " (N=" + std::to_string(fit.chain.size()) + ")";
      models.push_back(std::move(m));
    } catch (const std::invalid_argument&) {
      // A tolerance the chain cannot meet is reported by its absence from the table.
    }
  }
  for (int n : options.meshTessellations) {
    auto geometry = std::make_shared<const FclGeometry>(FclGeometry::fromMesh(submunitionMesh(n, n)));
    Model m;
    m.name = "mesh " + std::to_string(n) + "x" + std::to_string(n);
    m.kind = ModelKind::kMesh;
    m.parameter = n;
    m.deviation = submunitionMeshDeviation(n, n);
    m.elements = static_cast<int>(submunitionMesh(n, n).triangles.size());
    m.contact = [geometry](const ContactCase& c) {
      return fclContact(*geometry, {c.a.origin, c.a.rotation}, *geometry, {c.b.origin, c.b.rotation});
    };
    models.push_back(std::move(m));
  }
  for (int n : options.meshFirstContact) {
    // FCL's cheapest mesh-mesh query: stop at the first contact (what a user who wants only a
    // normal would ask), against fclContact's average of up to kMaxFclContacts.
    const TriangleMesh mesh = submunitionMesh(n, n);
    auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    std::vector<fcl::Triangle> triangles;
    for (const Eigen::Vector3i& t : mesh.triangles)
      triangles.emplace_back(static_cast<std::size_t>(t(0)), static_cast<std::size_t>(t(1)),
                             static_cast<std::size_t>(t(2)));
    bvh->beginModel(static_cast<int>(triangles.size()), static_cast<int>(mesh.vertices.size()));
    bvh->addSubModel(mesh.vertices, triangles);
    bvh->endModel();
    Model m;
    m.name = "mesh " + std::to_string(n) + "x" + std::to_string(n) + " first contact";
    m.kind = ModelKind::kPrimitive;
    m.parameter = n;
    m.deviation = submunitionMeshDeviation(n, n);
    m.elements = static_cast<int>(mesh.triangles.size());
    m.contact = [bvh](const ContactCase& c) {
      fcl::Transform3d tfA = fcl::Transform3d::Identity(), tfB = fcl::Transform3d::Identity();
      tfA.linear() = c.a.rotation, tfA.translation() = c.a.origin;
      tfB.linear() = c.b.rotation, tfB.translation() = c.b.origin;
      return primitiveContact(*bvh, tfA, *bvh, tfB);
    };
    models.push_back(std::move(m));
  }
  if (options.canal) {
    // The canal of the exact profile (its ogive detected as an arc): no resolution knob on
    // this body, as rho(s) is exact piece by piece. Its tolerance is a verified bound; built
    // with a loose one, the deviation it reports is what the canal can meet (the boattail's
    // shoulder rounded by the sphere touching both sides; the base rim left out).
    // The ogive goes in as 27 chords of 10 um sagitta, from which canalFromProfile detects
    // the arc: given the 1 nm chords the chains use (2790 points) it keeps every chord as a
    // piece, and its contact search then misses most nose contacts (measured; see
    // docs/accuracy.md).
    const RevolutionProfile canalProfile = profileOf(body, 1e-5);
    auto canal = std::make_shared<const CanalSurface>(canalFromProfile(canalProfile, 1.0));
    Model m;
    m.name = "canal";
    m.kind = ModelKind::kCanal;
    m.deviation = canalDeviation(profile, *canal);  // against the fine profile
    m.parameter = m.deviation;
    m.elements = canal->pieceCount();
    m.contact = [canal](const ContactCase& c) {
      return canalContact({canal.get(), c.a.origin, c.a.axis()}, {canal.get(), c.b.origin, c.b.axis()});
    };
    models.push_back(std::move(m));
  }
  if (options.primitives) {
    using namespace meshgen;
    // Whole-body stand-ins: the bounding cylinder (0.30 m x 0.03 m) and the capsule of the
    // same length and radius (deviation not computed: -1).
    models.push_back(primitiveModel("FCL cylinder", std::make_shared<fcl::Cylinderd>(kRadius, kLength),
                                    0.5 * kLength, -1.0));
    models.push_back(primitiveModel("FCL capsule",
                                    std::make_shared<fcl::Capsuled>(kRadius, kLength - 2.0 * kRadius),
                                    0.5 * kLength, -1.0));
    for (int n : {16, 32}) {
      const TriangleMesh mesh = submunitionMesh(n, n);
      models.push_back(convexModel(mesh, n, submunitionMeshDeviation(n, n)));
    }
  }
  return models;
}

}  // namespace scatter::accuracy
