// Writes the bundled meshes of meshes/ (see meshes/README.md for what each is):
//   make_meshes OUTPUT_DIR
// Each body is lofted from rings of vertices at stations along its axis, so every mesh is
// closed and outward oriented by construction. Units: metres. Binary STL.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "submunition_loft.h"

namespace {

using namespace scatter::meshgen;

void writeBinaryStl(const std::string& path, const std::vector<Tri>& tris, const std::string& name) {
  std::ofstream out(path, std::ios::binary);
  char header[80] = {};
  std::snprintf(header, sizeof header, "scatter meshes/generator: %s (m)", name.c_str());
  out.write(header, 80);
  const auto count = static_cast<std::uint32_t>(tris.size());
  out.write(reinterpret_cast<const char*>(&count), 4);
  auto put = [&](double v) {
    const auto f = static_cast<float>(v);
    out.write(reinterpret_cast<const char*>(&f), 4);
  };
  for (const Tri& t : tris) {
    const double ux = t.b.x - t.a.x, uy = t.b.y - t.a.y, uz = t.b.z - t.a.z;
    const double vx = t.c.x - t.a.x, vy = t.c.y - t.a.y, vz = t.c.z - t.a.z;
    double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const double n = std::sqrt(nx * nx + ny * ny + nz * nz);
    if (n > 0.0) nx /= n, ny /= n, nz /= n;
    put(nx), put(ny), put(nz);
    for (const P3& p : {t.a, t.b, t.c}) put(p.x), put(p.y), put(p.z);
    const std::uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(&attribute), 2);
  }
  if (!out) throw std::runtime_error("cannot write " + path);
  std::cout << path << ": " << tris.size() << " triangles\n";
}

// Four fins on the boattail and rear cylinder: within a fin's angular half-width the ring
// reaches out to the fin tip radius, so the body stays one closed loft but loses its
// rotational symmetry.
double finnedRadius(double x, double theta) {
  const double body = submunitionRadius(x);
  constexpr double finEnd = 0.10, finTip = 0.045, halfWidth = 0.06;  // rad, about 2 mm at r
  if (x > finEnd) return body;
  const double sector = std::fmod(theta + 0.25 * kPi, 0.5 * kPi) - 0.25 * kPi;  // nearest fin
  if (std::abs(sector) > halfWidth) return body;
  const double taper = 1.0 - 0.5 * x / finEnd;  // fins sweep back towards the base
  return std::max(body, finTip * taper + body * (1.0 - taper));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_meshes OUTPUT_DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  try {
    auto revolution = [](double x, double) { return submunitionRadius(x); };
    writeBinaryStl(dir + "/submunition-coarse.stl", loft(stations(16), 16, revolution),
                   "submunition 16x16");
    writeBinaryStl(dir + "/submunition-fine.stl", loft(stations(96), 128, revolution),
                   "submunition 96x128");
    // Fins need many ring vertices for the narrow angular sectors to be resolved.
    writeBinaryStl(dir + "/submunition-finned.stl", loft(stations(48), 256, finnedRadius),
                   "finned submunition 48x256");
  } catch (const std::exception& e) {
    std::cerr << "make_meshes: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
