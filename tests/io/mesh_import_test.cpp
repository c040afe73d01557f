// io::importMesh: the bundled meshes import closed with the volume an independent STL reading
// gives; every third-party model assimp ships (STL, OBJ, PLY, OFF, 3MF, glTF2) imports or fails
// with io::InputError, never a crash or another exception, and the invalid/ ones fail or come
// in open; several meshes and nested nodes keep their vertex offsets and transforms; inverted
// meshes are flipped and said, open ones reported, scale applied, bad paths and files refused.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/geometry/test_meshes.h"
#include "core/mesh_body.h"
#include "geometry/mesh_topology.h"
#include "io/mesh_import.h"
#include "io/scene.h"

namespace scatter::io {
namespace {

namespace fs = std::filesystem;

const fs::path kModels = "/usr/share/assimp/models";

class MeshImport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("scatter_mesh_import_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  fs::path dir_;
};

// A unit cube [0, 1]^3 (times `size`, moved by `offset`), triangles outward.
TriangleMesh cube(double size = 1.0, const Vec3& offset = Vec3::Zero()) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(offset + size * Vec3((i & 1) ? 1.0 : 0.0, (i & 2) ? 1.0 : 0.0, (i & 4) ? 1.0 : 0.0));
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  return m;
}

std::string asciiStl(const TriangleMesh& m) {
  std::string s = "solid test\n";
  char line[160];
  for (const Eigen::Vector3i& t : m.triangles) {
    s += "facet normal 0 0 0\nouter loop\n";
    for (int k = 0; k < 3; ++k) {
      const Vec3& v = m.vertices[t(k)];
      std::snprintf(line, sizeof line, "vertex %.17g %.17g %.17g\n", v.x(), v.y(), v.z());
      s += line;
    }
    s += "endloop\nendfacet\n";
  }
  return s + "endsolid test\n";
}

TriangleMesh readBinaryStl(const fs::path& path) { return testing::readBinaryStl(path.string()); }

bool hasNote(const ImportedMesh& m, const std::string& word) {
  for (const std::string& n : m.notes)
    if (n.find(word) != std::string::npos) return true;
  return false;
}

// What every successful import must satisfy, whatever the file.
void expectConsistent(const ImportedMesh& m, const std::string& what) {
  ASSERT_FALSE(m.mesh.triangles.empty()) << what;
  for (const Vec3& v : m.mesh.vertices) ASSERT_TRUE(v.allFinite()) << what;
  const int n = static_cast<int>(m.mesh.vertices.size());
  for (const Eigen::Vector3i& t : m.mesh.triangles)
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(t(k) >= 0 && t(k) < n) << what;
  const MeshTopology t = meshTopology(m.mesh);
  EXPECT_EQ(t.boundaryEdges, m.topology.boundaryEdges) << what;
  EXPECT_EQ(t.nonManifoldEdges, m.topology.nonManifoldEdges) << what;
  EXPECT_EQ(t.inconsistentEdges, m.topology.inconsistentEdges) << what;
  EXPECT_EQ(m.signedVolume, signedVolume(m.mesh)) << what;
  if (m.watertight()) {
    EXPECT_GT(m.signedVolume, 0.0) << what;  // closed meshes come out outward
  } else {
    EXPECT_FALSE(m.flipped) << what;
    EXPECT_TRUE(hasNote(m, "open mesh")) << what;
  }
}

TEST_F(MeshImport, BundledMeshesAreClosedWithTheirVolume) {
  for (const char* name : {"submunition-coarse.stl", "submunition-fine.stl", "submunition-finned.stl"}) {
    const fs::path path = fs::path(SCATTER_SOURCE_DIR) / "meshes" / name;
    const ImportedMesh m = importMesh(path, 1.0);
    expectConsistent(m, name);
    EXPECT_TRUE(m.watertight()) << name;
    EXPECT_FALSE(m.flipped) << name;
    EXPECT_EQ(m.droppedDegenerateTriangles, 0) << name;
    const TriangleMesh reference = readBinaryStl(path);
    EXPECT_EQ(m.mesh.triangles.size(), reference.triangles.size()) << name;
    EXPECT_EQ(m.mesh.vertices.size(), reference.vertices.size()) << name;
    EXPECT_NEAR(m.signedVolume, signedVolume(reference), 1e-12 * signedVolume(reference)) << name;
    EXPECT_GT(m.signedVolume, 6e-4) << name;  // about pi 0.03^2 0.3 less the boattail and ogive
    EXPECT_LT(m.signedVolume, 8.5e-4) << name;
    // Joined as it is read, the import is the independent reading joined afterwards, vertex
    // for vertex and index for index (first occurrences, in file order), and scaled exactly.
    EXPECT_EQ(m.mesh.vertices, reference.vertices) << name;
    EXPECT_EQ(m.mesh.triangles, reference.triangles) << name;
    EXPECT_EQ(m.joinedVertices, static_cast<int>(3 * reference.triangles.size() - reference.vertices.size())) << name;
    const ImportedMesh mm = importMesh(path, 1e-3);
    ASSERT_EQ(mm.mesh.vertices.size(), reference.vertices.size()) << name;
    for (std::size_t i = 0; i < reference.vertices.size(); ++i)
      ASSERT_EQ(mm.mesh.vertices[i], reference.vertices[i] * 1e-3) << name << " " << i;
  }
}

// Model files under the assimp test folders (one level, and one level of glTF2 sub-folders),
// without the side files (materials, textures, buffers).
std::vector<fs::path> thirdPartyModels() {
  std::vector<fs::path> files;
  const std::set<std::string> skip = {".mtl", ".jpg", ".png", ".bin", ".txt", ".md"};
  auto add = [&](const fs::path& dir) {
    if (!fs::is_directory(dir)) return;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && !skip.count(e.path().extension().string())) files.push_back(e.path());
  };
  for (const char* dir : {"STL", "OBJ", "PLY", "OFF", "3MF"}) add(kModels / dir);
  if (fs::is_directory(kModels / "glTF2"))
    for (const auto& e : fs::directory_iterator(kModels / "glTF2"))
      if (e.is_directory()) add(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST_F(MeshImport, ThirdPartyModelsImportOrFailWithInputError) {
  const std::vector<fs::path> files = thirdPartyModels();
  if (files.size() < 20) GTEST_SKIP() << "assimp test models not installed under " << kModels;
  int imported = 0, refused = 0;
  for (const fs::path& file : files) {
    try {
      const ImportedMesh m = importMesh(file, 1.0);
      expectConsistent(m, file.string());
      ++imported;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), file.string());
      EXPECT_EQ(std::string(e.what()).find(file.string()), 0u) << e.what();
      ++refused;
    } catch (const std::exception& e) {
      ADD_FAILURE() << file << ": not an InputError: " << e.what();
    }
  }
  std::cout << "[ import ] " << files.size() << " third-party models: " << imported << " imported, "
            << refused << " refused with InputError\n";
  EXPECT_GT(imported, 20);
  EXPECT_GT(refused, 5);
  // Known answers among them.
  auto volume = [](const fs::path& f) { return importMesh(f, 1.0).signedVolume; };
  for (const char* f : {"OBJ/box.obj", "PLY/cube.ply", "OFF/Cube.off", "glTF2/BoxTextured-glTF/BoxTextured.gltf"}) {
    if (fs::exists(kModels / f)) {
      EXPECT_NEAR(volume(kModels / f), 1.0, 1e-6) << f;
    }
  }
  if (fs::exists(kModels / "3MF/box.3mf")) {
    EXPECT_NEAR(volume(kModels / "3MF/box.3mf"), 6000.0, 1e-3);
  }
  const fs::path infinite = kModels / "glTF2/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb";
  if (fs::exists(infinite)) {
    EXPECT_THROW(importMesh(infinite, 1.0), InputError);
  }
  const fs::path recursive = kModels / "glTF2/RecursiveNodes/RecursiveNodes.gltf";
  if (fs::exists(recursive)) {
    EXPECT_THROW(importMesh(recursive, 1.0), InputError);
  }
}

// The address space capped for a while, so a file that makes assimp allocate hundreds of
// gigabytes (invalid/OutOfMemory.off) fails at once with bad_alloc inside assimp instead of
// taking the machine's memory first.
class AddressSpaceCap {
 public:
  explicit AddressSpaceCap(std::size_t headroomBytes) {
    getrlimit(RLIMIT_AS, &saved_);
    std::ifstream statm("/proc/self/statm");
    std::size_t pages = 0;
    statm >> pages;
    rlimit capped = saved_;
    const rlim_t want = static_cast<rlim_t>(pages) * static_cast<rlim_t>(sysconf(_SC_PAGESIZE)) + headroomBytes;
    if (saved_.rlim_cur == RLIM_INFINITY || want < saved_.rlim_cur) capped.rlim_cur = want;
    active_ = pages > 0 && setrlimit(RLIMIT_AS, &capped) == 0;
  }
  ~AddressSpaceCap() {
    if (active_) setrlimit(RLIMIT_AS, &saved_);
  }
  bool active() const { return active_; }

 private:
  rlimit saved_{};
  bool active_ = false;
};

TEST_F(MeshImport, InvalidModelsFailWithInputErrorOrImportOpen) {
  const fs::path dir = kModels / "invalid";
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " not installed";
  int seen = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().extension() == ".txt") continue;
    ++seen;
    const AddressSpaceCap cap(std::size_t{2} << 30);
    ASSERT_TRUE(cap.active());
    try {
      const ImportedMesh m = importMesh(e.path(), 1.0);
      EXPECT_FALSE(m.watertight()) << e.path();
      expectConsistent(m, e.path().string());
    } catch (const InputError& error) {
      EXPECT_EQ(error.file(), e.path().string());
    } catch (const std::exception& error) {
      ADD_FAILURE() << e.path() << ": not an InputError: " << error.what();
    }
  }
  EXPECT_GT(seen, 10);
}

TEST_F(MeshImport, OffHeaderClaimingMoreVerticesIsAnErrorNotAnAbort) {
  // The shape of invalid/OutOfMemory.off at a size that allocates nothing much: the header
  // asks for 1000 vertices, the face lines are read as vertices, and the 6 faces are left with
  // no indices. Without aiProcess_ValidateDataStructure, Triangulate's assertion aborted here.
  std::string off = "OFF\n1000 6 0\n";
  for (int i = 0; i < 8; ++i)
    off += std::to_string((i & 1) - 0.5) + " " + std::to_string(((i >> 1) & 1) - 0.5) + " " +
           std::to_string(((i >> 2) & 1) - 0.5) + "\n";
  off += "4 0 1 3 2\n4 2 3 5 4\n4 4 5 7 6\n4 6 7 1 0\n4 1 7 5 3\n4 6 0 2 4\n";
  EXPECT_THROW(importMesh(write("short.off", off), 1.0), InputError);
}

// Headers that declare more elements than their file holds are refused before assimp reads
// them (io/mesh_header_check.h): assimp's invalid/OutOfMemory.off, and a PLY in ascii and in
// binary declaring 10^9 vertices. Without the check, assimp 5.2 fills 16 GB and 6 GB for them.
// The address space stays capped, so that if the check ever goes, the test fails with
// assimp's bad_alloc instead of taking the machine's memory.
TEST_F(MeshImport, HeadersDeclaringMoreThanTheFileHoldsAreRefusedBeforeAssimp) {
  std::vector<fs::path> bombs;
  const fs::path off = kModels / "invalid/OutOfMemory.off";
  if (fs::exists(off)) bombs.push_back(off);
  const std::string elements =
      "element vertex 1000000000\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  bombs.push_back(write("bomb-ascii.ply", "ply\nformat ascii 1.0\n" + elements +
                                              "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
  bombs.push_back(
      write("bomb-binary.ply",
            "ply\nformat binary_little_endian 1.0\n" + elements + std::string(60, '\0')));
  for (const fs::path& bomb : bombs) {
    const AddressSpaceCap cap(std::size_t{2} << 30);
    ASSERT_TRUE(cap.active());
    try {
      importMesh(bomb, 1.0, "geometry.file");
      ADD_FAILURE() << bomb << ": imported";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), bomb.string());
      EXPECT_EQ(e.key(), "geometry.file");
      EXPECT_NE(e.problem().find("header declares"), std::string::npos) << e.problem();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line";
    }
  }
}

// Scale across double precision's range: inside 1e-60 to 1e60 m the mesh imports and its
// volume is the unit one times scale^3 (and its bounding sphere scales with it); outside, or
// where the inertia (size^5) would underflow or overflow, it is an InputError or
// makeMeshBody's std::invalid_argument naming the reason, never NaN, zero or infinite moments.
TEST_F(MeshImport, ExtremeScalesImportExactlyOrAreRefused) {
  const fs::path file = fs::path(SCATTER_SOURCE_DIR) / "meshes/submunition-coarse.stl";
  const MeshBody unit = makeMeshBody(importMesh(file, 1.0).mesh);
  int imported = 0, refused = 0;
  for (double scale : {1e-200, 1e-100, 1e-61, 1e-50, 1e-20, 1e-3, 1e3, 1e20, 1e50, 1e59, 1e61,
                       1e100, 1e200}) {
    try {
      const MeshBody body = makeMeshBody(importMesh(file, scale).mesh);
      ++imported;
      EXPECT_NEAR(body.unitDensity.volume / (scale * scale * scale), unit.unitDensity.volume,
                  1e-12 * unit.unitDensity.volume)
          << scale;
      EXPECT_TRUE(body.unitDensity.inertiaAboutCentroid.allFinite()) << scale;
      EXPECT_GE(body.principal.moments.minCoeff(), std::numeric_limits<double>::min()) << scale;
      EXPECT_NEAR(body.shape->boundingSphere.radius / scale, unit.shape->boundingSphere.radius,
                  1e-12 * unit.shape->boundingSphere.radius)
          << scale;
    } catch (const InputError& e) {
      ++refused;
      EXPECT_NE(e.problem().find("scale it nearer to metres"), std::string::npos) << e.problem();
    } catch (const std::invalid_argument& e) {
      ++refused;
      EXPECT_NE(std::string(e.what()).find("scale it nearer to metres"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(imported, 7);  // 1e-50 to 1e50, and 1e59 (3e58 m across: inertia about 1e293)
  EXPECT_EQ(refused, 6);
}

TEST_F(MeshImport, TwoObjectsInOneObjKeepTheirOffsets) {
  // OBJ indices run on across objects (1-based, file-wide); assimp gives each object its own
  // mesh with local indices, and the importer must add each mesh's own vertex offset.
  std::string obj = "# two cubes\n";
  const TriangleMesh a = cube(1.0), b = cube(2.0, Vec3(5.0, 0.0, 0.0));
  int base = 1;
  for (const auto& [name, m] : {std::pair{"first", &a}, std::pair{"second", &b}}) {
    obj += std::string("o ") + name + "\n";
    for (const Vec3& v : m->vertices) obj += "v " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) + "\n";
    // Quads (two triangles of the cube's triangle list share each face): written as triangles
    // for the first cube, as quads for the second so assimp's triangulation runs too.
    if (m == &a) {
      for (const Eigen::Vector3i& t : m->triangles)
        obj += "f " + std::to_string(base + t(0)) + " " + std::to_string(base + t(1)) + " " + std::to_string(base + t(2)) + "\n";
    } else {
      const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
      for (const auto& q : quads)
        obj += "f " + std::to_string(base + q[0]) + " " + std::to_string(base + q[1]) + " " +
               std::to_string(base + q[2]) + " " + std::to_string(base + q[3]) + "\n";
    }
    base += 8;
  }
  const ImportedMesh m = importMesh(write("two.obj", obj), 1.0);
  expectConsistent(m, "two.obj");
  EXPECT_EQ(m.sourceMeshes, 2);
  EXPECT_TRUE(m.watertight());
  EXPECT_FALSE(m.flipped);
  EXPECT_EQ(m.mesh.vertices.size(), 16u);
  EXPECT_EQ(m.mesh.triangles.size(), 24u);
  EXPECT_NEAR(m.signedVolume, 1.0 + 8.0, 1e-12);
  const MeshMassProperties mp = meshMassProperties(m.mesh);
  EXPECT_LE((mp.centroid - (1.0 * Vec3(0.5, 0.5, 0.5) + 8.0 * Vec3(6.0, 1.0, 1.0)) / 9.0).norm(), 1e-12);
  for (const TriangleMesh* c : {&a, &b})
    for (const Vec3& v : c->vertices) {
      bool found = false;
      for (const Vec3& w : m.mesh.vertices) found = found || (w - v).norm() < 1e-12;
      EXPECT_TRUE(found) << v.transpose();
    }
}

std::string base64(const std::vector<unsigned char>& data) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < data.size(); i += 3) {
    const unsigned n = (data[i] << 16) | ((i + 1 < data.size() ? data[i + 1] : 0) << 8) |
                       (i + 2 < data.size() ? data[i + 2] : 0);
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += i + 1 < data.size() ? table[(n >> 6) & 63] : '=';
    out += i + 2 < data.size() ? table[n & 63] : '=';
  }
  return out;
}

// A glTF binary buffer: the float32 vertices of `points` (each copy moved by one of `offsets`),
// then the uint16 indices of one outward tetrahedron, little-endian.
std::vector<unsigned char> tetrahedraBuffer(const std::array<Vec3, 4>& points,
                                            std::initializer_list<Vec3> offsets) {
  std::vector<unsigned char> buffer;
  for (const Vec3& offset : offsets)
    for (const Vec3& v : points)
      for (int k = 0; k < 3; ++k) {
        const float f = static_cast<float>(v(k) + offset(k));
        unsigned char bytes[4];
        std::memcpy(bytes, &f, 4);
        buffer.insert(buffer.end(), bytes, bytes + 4);
      }
  for (std::uint16_t i : {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3}) {
    buffer.push_back(static_cast<unsigned char>(i & 0xff));
    buffer.push_back(static_cast<unsigned char>(i >> 8));
  }
  return buffer;
}

TEST_F(MeshImport, GltfNestedNodesAndTwoPrimitivesArePlacedByTheirTransforms) {
  // One mesh with two primitives (assimp: two meshes in one node), tetrahedra P and Q = P + 3x,
  // used by node 0 (translation (10, 0, 0)) and by its child node 1 (translation (0, 5, 0),
  // 90 degrees about z, scale 2): four tetrahedra, the child's at T0 T1.
  const std::array<Vec3, 4> p = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  const Vec3 shift(3.0, 0.0, 0.0);
  const std::vector<unsigned char> buffer = tetrahedraBuffer(p, {Vec3(Vec3::Zero()), shift});
  const std::string gltf = R"({
  "asset": {"version": "2.0"},
  "scene": 0,
  "scenes": [{"nodes": [0]}],
  "nodes": [
    {"translation": [10, 0, 0], "mesh": 0, "children": [1]},
    {"translation": [0, 5, 0], "rotation": [0, 0, 0.70710678118654752, 0.70710678118654752],
     "scale": [2, 2, 2], "mesh": 0}
  ],
  "meshes": [{"primitives": [
    {"attributes": {"POSITION": 0}, "indices": 2, "mode": 4},
    {"attributes": {"POSITION": 1}, "indices": 2, "mode": 4}
  ]}],
  "accessors": [
    {"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": 4, "type": "VEC3",
     "min": [0, 0, 0], "max": [1, 1, 1]},
    {"bufferView": 0, "byteOffset": 48, "componentType": 5126, "count": 4, "type": "VEC3",
     "min": [3, 0, 0], "max": [4, 1, 1]},
    {"bufferView": 1, "byteOffset": 0, "componentType": 5123, "count": 12, "type": "SCALAR"}
  ],
  "bufferViews": [
    {"buffer": 0, "byteOffset": 0, "byteLength": 96},
    {"buffer": 0, "byteOffset": 96, "byteLength": 24}
  ],
  "buffers": [{"byteLength": 120, "uri": "data:application/octet-stream;base64,)" +
                           base64(buffer) + R"("}]
})";
  const ImportedMesh m = importMesh(write("nested.gltf", gltf), 1.0);
  expectConsistent(m, "nested.gltf");
  EXPECT_EQ(m.sourceMeshes, 4);
  EXPECT_TRUE(m.watertight());
  EXPECT_EQ(m.mesh.vertices.size(), 16u);
  EXPECT_EQ(m.mesh.triangles.size(), 16u);
  // Two unit tetrahedra (1/6 each) and two scaled by 2 (8/6 each).
  EXPECT_NEAR(m.signedVolume, (2.0 + 16.0) / 6.0, 1e-6);
  const Vec3 t0(10.0, 0.0, 0.0), t1(0.0, 5.0, 0.0);
  const Mat3 r1 = Eigen::AngleAxisd(0.5 * 3.14159265358979323846, Vec3::UnitZ()).toRotationMatrix();
  std::vector<Vec3> expected;
  for (const Vec3& offset : {Vec3(Vec3::Zero()), shift})
    for (const Vec3& v : p) {
      expected.push_back(t0 + v + offset);
      expected.push_back(t0 + t1 + r1 * (2.0 * (v + offset)));
    }
  for (const Vec3& v : expected) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const Vec3& w : m.mesh.vertices) nearest = std::min(nearest, (w - v).norm());
    EXPECT_LT(nearest, 1e-5) << v.transpose();  // float coordinates
  }
}

TEST_F(MeshImport, GltfSmallNodeTransformIsApplied) {
  // A translation of 4 mm and a scale of 1.005: inside the 1e-2 that assimp's
  // aiMatrix4x4::IsIdentity() would call the identity, and still applied.
  const std::array<Vec3, 4> p = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  const std::vector<unsigned char> buffer = tetrahedraBuffer(p, {Vec3(Vec3::Zero())});
  const std::string gltf = R"({
  "asset": {"version": "2.0"},
  "scene": 0,
  "scenes": [{"nodes": [0]}],
  "nodes": [{"translation": [0.004, 0, 0], "scale": [1.005, 1.005, 1.005], "mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": 4}]}],
  "accessors": [
    {"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": 4, "type": "VEC3",
     "min": [0, 0, 0], "max": [1, 1, 1]},
    {"bufferView": 1, "byteOffset": 0, "componentType": 5123, "count": 12, "type": "SCALAR"}
  ],
  "bufferViews": [
    {"buffer": 0, "byteOffset": 0, "byteLength": 48},
    {"buffer": 0, "byteOffset": 48, "byteLength": 24}
  ],
  "buffers": [{"byteLength": 72, "uri": "data:application/octet-stream;base64,)" +
                           base64(buffer) + R"("}]
})";
  const ImportedMesh m = importMesh(write("small.gltf", gltf), 1.0);
  expectConsistent(m, "small.gltf");
  ASSERT_EQ(m.mesh.vertices.size(), 4u);
  for (const Vec3& v : p) {
    const Vec3 expected = Vec3(0.004, 0.0, 0.0) + 1.005 * v;
    double nearest = std::numeric_limits<double>::infinity();
    for (const Vec3& w : m.mesh.vertices) nearest = std::min(nearest, (w - expected).norm());
    EXPECT_LT(nearest, 1e-6) << expected.transpose();  // float transform and coordinates
  }
  EXPECT_NEAR(m.signedVolume, std::pow(1.005, 3) / 6.0, 1e-6);
}

TEST_F(MeshImport, InvertedMeshIsFlippedAndNoted) {
  TriangleMesh inward = cube(2.0, Vec3(-1.0, 4.0, 0.5));
  flipOrientation(inward);
  const ImportedMesh m = importMesh(write("inward.stl", asciiStl(inward)), 1.0);
  expectConsistent(m, "inward.stl");
  EXPECT_TRUE(m.watertight());
  EXPECT_TRUE(m.flipped);
  EXPECT_TRUE(hasNote(m, "flipped"));
  EXPECT_NEAR(m.signedVolume, 8.0, 1e-12);
  // And an outward one is left alone.
  const ImportedMesh out = importMesh(write("outward.stl", asciiStl(cube(2.0))), 1.0);
  EXPECT_FALSE(out.flipped);
  EXPECT_TRUE(out.notes.empty());
  EXPECT_NEAR(out.signedVolume, 8.0, 1e-12);
}

TEST_F(MeshImport, OpenMeshIsReportedNotWatertight) {
  TriangleMesh open = cube();
  open.triangles.erase(open.triangles.begin(), open.triangles.begin() + 2);  // the z = 0 face
  const ImportedMesh m = importMesh(write("open.stl", asciiStl(open)), 1.0);
  expectConsistent(m, "open.stl");
  EXPECT_FALSE(m.watertight());
  EXPECT_EQ(m.topology.boundaryEdges, 4);
  EXPECT_EQ(m.topology.nonManifoldEdges, 0);
  EXPECT_EQ(m.topology.inconsistentEdges, 0);
  EXPECT_TRUE(hasNote(m, "open mesh"));
}

TEST_F(MeshImport, DegenerateTrianglesAreDroppedAndCounted) {
  TriangleMesh m = cube();
  m.vertices.emplace_back(0.5, 0.0, 0.0);
  m.triangles.emplace_back(0, 8, 1);  // on the edge 0-1: zero area
  const ImportedMesh out = importMesh(write("degenerate.stl", asciiStl(m)), 1.0);
  expectConsistent(out, "degenerate.stl");
  EXPECT_EQ(out.droppedDegenerateTriangles, 1);
  EXPECT_TRUE(hasNote(out, "degenerate"));
  EXPECT_TRUE(out.watertight());
  EXPECT_EQ(out.mesh.triangles.size(), 12u);
}

TEST_F(MeshImport, ScaleIsApplied) {
  const fs::path file = write("cube.stl", asciiStl(cube(2.0, Vec3(1.0, 2.0, 3.0))));
  const ImportedMesh metres = importMesh(file, 1.0);
  const ImportedMesh millimetres = importMesh(file, 1e-3);
  ASSERT_EQ(millimetres.mesh.vertices.size(), metres.mesh.vertices.size());
  for (std::size_t i = 0; i < metres.mesh.vertices.size(); ++i)
    EXPECT_EQ(millimetres.mesh.vertices[i], metres.mesh.vertices[i] * 1e-3);
  EXPECT_NEAR(millimetres.signedVolume, 8e-9, 1e-21);
  // A finite scale that takes a finite coordinate past the largest double is refused, not
  // turned into an infinite vertex.
  try {
    importMesh(write("far.stl", asciiStl(cube(1e30))), 1e300, "bodies[0].geometry.scale");
    ADD_FAILURE() << "overflowing scale accepted";
  } catch (const InputError& e) {
    EXPECT_NE(e.problem().find("overflows once scaled"), std::string::npos) << e.what();
  }
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    try {
      importMesh(file, bad, "bodies[0].geometry.scale");
      ADD_FAILURE() << "scale " << bad << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(e.problem().find("scale"), std::string::npos) << e.what();
      EXPECT_EQ(e.key(), "bodies[0].geometry.scale");
    }
  }
}

TEST_F(MeshImport, MissingEmptyAndNonMeshFilesAreInputErrors) {
  const fs::path missing = dir_ / "nowhere.stl";
  try {
    importMesh(missing, 1.0, "bodies[2].geometry.file");
    ADD_FAILURE() << "a missing file imported";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), missing.string());
    EXPECT_EQ(e.key(), "bodies[2].geometry.file");
    EXPECT_NE(e.problem().find("not found"), std::string::npos) << e.what();
  }
  EXPECT_THROW(importMesh(dir_, 1.0), InputError);  // a directory
  for (const char* name : {"empty.stl", "empty.obj", "empty.gltf", "empty"})
    EXPECT_THROW(importMesh(write(name, ""), 1.0), InputError) << name;
  EXPECT_THROW(importMesh(write("text.stl", "this is not a mesh\n"), 1.0), InputError);
  EXPECT_THROW(importMesh(write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\np 1 2 3\n"), 1.0), InputError);
}

}  // namespace
}  // namespace scatter::io
