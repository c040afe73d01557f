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

namespace {

constexpr double kPi = 3.14159265358979323846;

struct P3 {
  double x, y, z;
};
struct Tri {
  P3 a, b, c;
};

// The ogive-cylinder-boattail submunition of the paper's Fig. 2: length 0.30 m, radius
// 0.03 m; base at x = 0, nose tip at x = 0.30. Boattail 0.04 m from r = 0.022 m, cylinder to
// x = 0.21 m, tangent ogive of 0.09 m (ogive radius (R^2 + L^2) / (2 R) = 0.15 m).
constexpr double kLength = 0.30, kRadius = 0.03, kBoattail = 0.04, kBaseRadius = 0.022,
                 kOgive = 0.09;

double submunitionRadius(double x) {
  if (x <= kBoattail) return kBaseRadius + (kRadius - kBaseRadius) * x / kBoattail;
  const double ogiveStart = kLength - kOgive;
  if (x <= ogiveStart) return kRadius;
  const double rho = (kRadius * kRadius + kOgive * kOgive) / (2.0 * kRadius);
  const double u = x - ogiveStart;
  return std::max(0.0, std::sqrt(rho * rho - u * u) - (rho - kRadius));
}

// Stations: cosine-spaced on the ogive (curvature near the tip), uniform elsewhere.
std::vector<double> stations(int alongCount) {
  std::vector<double> xs = {0.0, kBoattail};
  const double ogiveStart = kLength - kOgive;
  const int cylinderCount = std::max(1, alongCount / 4);
  for (int i = 1; i <= cylinderCount; ++i)
    xs.push_back(kBoattail + (ogiveStart - kBoattail) * i / cylinderCount);
  const int ogiveCount = std::max(2, alongCount - cylinderCount - 1);
  for (int i = 1; i <= ogiveCount; ++i)
    xs.push_back(ogiveStart + kOgive * std::sin(0.5 * kPi * i / ogiveCount));
  xs.back() = kLength;
  return xs;
}

// radius(x, theta): the ring's radius at each angle (theta-dependent for the fins).
std::vector<Tri> loft(const std::vector<double>& xs, int around,
                      const std::function<double(double, double)>& radius) {
  std::vector<Tri> tris;
  auto ring = [&](double x, int j) {
    const double theta = 2.0 * kPi * (j % around) / around;  // j = around is j = 0, bit for bit
    const double r = radius(x, theta);
    return P3{x, r * std::cos(theta), r * std::sin(theta)};
  };
  // Base cap (normal -x) as a fan about the axis.
  const P3 base{xs.front(), 0.0, 0.0};
  for (int j = 0; j < around; ++j) tris.push_back({base, ring(xs.front(), j + 1), ring(xs.front(), j)});
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    const bool tip = i + 2 == xs.size() && radius(xs[i + 1], 0.0) == 0.0;
    for (int j = 0; j < around; ++j) {
      const P3 a = ring(xs[i], j), b = ring(xs[i], j + 1);
      if (tip) {
        tris.push_back({a, b, P3{xs[i + 1], 0.0, 0.0}});
        continue;
      }
      const P3 c = ring(xs[i + 1], j + 1), d = ring(xs[i + 1], j);
      tris.push_back({a, b, c});
      tris.push_back({a, c, d});
    }
  }
  if (radius(xs.back(), 0.0) > 0.0) {
    const P3 top{xs.back(), 0.0, 0.0};
    for (int j = 0; j < around; ++j) tris.push_back({top, ring(xs.back(), j), ring(xs.back(), j + 1)});
  }
  return tris;
}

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
