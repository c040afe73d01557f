#include "geometry/revolution_profile.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

namespace scatter {
namespace {

struct Segment2 {
  double x0, r0, x1, r1;
};

// The closed meridian boundary: the profile plus the drops from its end points to the axis.
std::vector<Segment2> boundarySegments(const RevolutionProfile& profile) {
  const auto& p = profile.points;
  std::vector<Segment2> segments;
  segments.reserve(p.size() + 1);
  if (p.front().r > 0.0) segments.push_back({p.front().x, 0.0, p.front().x, p.front().r});
  for (std::size_t i = 0; i + 1 < p.size(); ++i)
    segments.push_back({p[i].x, p[i].r, p[i + 1].x, p[i + 1].r});
  if (p.back().r > 0.0) segments.push_back({p.back().x, p.back().r, p.back().x, 0.0});
  return segments;
}

double distanceToSegment(double x, double r, const Segment2& s) {
  const double dx = s.x1 - s.x0, dr = s.r1 - s.r0;
  const double len2 = dx * dx + dr * dr;
  double t = 0.0;
  if (len2 > 0.0) t = std::clamp(((x - s.x0) * dx + (r - s.r0) * dr) / len2, 0.0, 1.0);
  return std::hypot(x - (s.x0 + t * dx), r - (s.r0 + t * dr));
}

// Distance from the meridian point (x, r) to the union of the chain's spheres (<= 0 inside).
// The chain is sorted by x, so the search walks outwards from x and stops once no sphere
// further along the axis can be nearer.
double distanceToChain(const SphereChain& chain, double x, double r) {
  const auto& xs = chain.x;
  const int n = chain.size();
  const int start = static_cast<int>(std::lower_bound(xs.begin(), xs.end(), x) - xs.begin());
  double best = std::numeric_limits<double>::infinity();
  for (int k = start; k < n; ++k) {
    if (xs[k] - x - chain.maxRadius > best) break;
    best = std::min(best, std::hypot(x - xs[k], r) - chain.radius[k]);
  }
  for (int k = start - 1; k >= 0; --k) {
    if (x - xs[k] - chain.maxRadius > best) break;
    best = std::min(best, std::hypot(x - xs[k], r) - chain.radius[k]);
  }
  return best;
}

// Distance from the meridian point (x, r) to the closed boundary. The segments are in
// non-decreasing x (drop at the front, the profile, drop at the back), so the search starts at
// the segments spanning x and walks outwards while a segment could still be nearer.
double distanceToBoundary(const std::vector<Segment2>& segments, double x, double r) {
  const int n = static_cast<int>(segments.size());
  const int start = static_cast<int>(
      std::lower_bound(segments.begin(), segments.end(), x,
                       [](const Segment2& s, double value) { return s.x1 < value; }) -
      segments.begin());
  double best = std::numeric_limits<double>::infinity();
  for (int i = start; i < n && segments[i].x0 - x <= best; ++i)
    best = std::min(best, distanceToSegment(x, r, segments[i]));
  for (int i = start - 1; i >= 0 && x - segments[i].x1 <= best; --i)
    best = std::min(best, distanceToSegment(x, r, segments[i]));
  return best;
}

// Axial breakpoints of the envelope r^2(x) = max_k (rho_k^2 - (x - x_k)^2): sphere ends and
// the crossings of every two spheres whose axial extents overlap, sorted. Between two of them
// one sphere's quadratic is the envelope.
std::vector<double> envelopeBreakpoints(const SphereChain& chain) {
  const int n = chain.size();
  std::vector<double> cuts;
  for (int k = 0; k < n; ++k) {
    cuts.push_back(chain.x[k] - chain.radius[k]);
    cuts.push_back(chain.x[k] + chain.radius[k]);
    for (int l = k + 1; l < n && chain.x[l] - chain.x[k] <= 2.0 * chain.maxRadius; ++l) {
      const double dx = chain.x[l] - chain.x[k];
      if (dx <= 0.0) continue;
      // rho_k^2 - (x - x_k)^2 = rho_l^2 - (x - x_l)^2 is linear in x.
      const double rk2 = chain.radius[k] * chain.radius[k], rl2 = chain.radius[l] * chain.radius[l];
      cuts.push_back(0.5 * (chain.x[k] + chain.x[l]) + 0.5 * (rk2 - rl2) / dx);
    }
  }
  std::sort(cuts.begin(), cuts.end());
  return cuts;
}

// The sphere whose quadratic is the envelope at x (windowed on the sorted centres), or -1
// where no sphere covers x.
int envelopeSphere(const SphereChain& chain, double x) {
  const auto& xs = chain.x;
  const int first = static_cast<int>(
      std::lower_bound(xs.begin(), xs.end(), x - chain.maxRadius) - xs.begin());
  int best = -1;
  double bestR2 = 0.0;
  for (int k = first; k < chain.size() && xs[k] <= x + chain.maxRadius; ++k) {
    const double dx = x - xs[k];
    const double r2 = chain.radius[k] * chain.radius[k] - dx * dx;
    if (r2 > bestR2) best = k, bestR2 = r2;
  }
  return best;
}

// Largest distance from the surface of the union of spheres (its envelope, the creases between
// spheres included exactly) to the true boundary, sampled along each envelope arc at most
// `step` apart.
template <class Counted>
double envelopeToBoundary(const std::vector<Segment2>& segments, const SphereChain& chain,
                          double step, Counted&& counted) {
  const std::vector<double> cuts = envelopeBreakpoints(chain);
  double deviation = 0.0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double a = cuts[i], b = cuts[i + 1];
    if (!(b > a)) continue;
    const int k = envelopeSphere(chain, 0.5 * (a + b));
    if (k < 0) continue;  // a gap between spheres
    const double xk = chain.x[k], rho = chain.radius[k];
    // The arc of sphere k over [a, b], by polar angle about its centre.
    const double ta = std::acos(std::clamp((a - xk) / rho, -1.0, 1.0));
    const double tb = std::acos(std::clamp((b - xk) / rho, -1.0, 1.0));
    const int samples = std::max(1, static_cast<int>(std::ceil(rho * (ta - tb) / step)));
    for (int j = 0; j <= samples; ++j) {
      const double t = ta + (tb - ta) * j / samples;
      const double x = xk + rho * std::cos(t);
      if (!counted(x)) continue;
      deviation = std::max(deviation, distanceToBoundary(segments, x, rho * std::sin(t)));
    }
  }
  return deviation;
}

}  // namespace

void validateProfile(const RevolutionProfile& profile) {
  const auto& p = profile.points;
  if (p.size() < 2) throw std::invalid_argument("profile needs at least two points");
  double maxR = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::string where = "profile point " + std::to_string(i);
    if (!std::isfinite(p[i].x) || !std::isfinite(p[i].r))
      throw std::invalid_argument(where + ": not finite");
    if (p[i].r < 0.0) throw std::invalid_argument(where + ": negative radius");
    if (i > 0 && p[i].x < p[i - 1].x)
      throw std::invalid_argument(where + ": x decreases (points must be in increasing x)");
    maxR = std::max(maxR, p[i].r);
  }
  if (!(p.back().x > p.front().x)) throw std::invalid_argument("profile has zero length");
  if (!(maxR > 0.0)) throw std::invalid_argument("profile has no positive radius");
}

double profileRadius(const RevolutionProfile& profile, double x) {
  const auto& p = profile.points;
  if (x < p.front().x || x > p.back().x) return 0.0;
  double r = 0.0;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    if (x < p[i].x || x > p[i + 1].x) continue;
    const double dx = p[i + 1].x - p[i].x;
    const double t = dx > 0.0 ? (x - p[i].x) / dx : 1.0;
    r = std::max(r, p[i].r + t * (p[i + 1].r - p[i].r));
  }
  return r;
}

namespace {

// The two-way deviation of chainDeviation; with `sideOnly`, samples of either surface within
// the end zones (an end radius r_e from a flat end: x < x0 + r0 or x > x1 - r1) are skipped.
double deviationOf(const RevolutionProfile& profile, const SphereChain& chain, bool sideOnly) {
  const std::vector<Segment2> segments = boundarySegments(profile);
  const double zoneLo = profile.points.front().x + (sideOnly ? profile.points.front().r : 0.0);
  const double zoneHi = profile.points.back().x - (sideOnly ? profile.points.back().r : 0.0);
  auto counted = [&](double x) { return !sideOnly || (x >= zoneLo && x <= zoneHi); };
  // Samples 1/32 of the mean sphere spacing apart (and at most 2^20 along the body): the
  // distance is 1-Lipschitz along the boundary, so the sampled maximum is below the true one
  // by at most half a sample step, 1/64 of the spacing. (Not the smallest radius: a sphere at
  // a sharp nose tip can be arbitrarily small.)
  const double length = profile.points.back().x - profile.points.front().x;
  const double step = std::max(length / (32.0 * chain.size()), length / 1048576.0);
  double deviation = 0.0;
  for (const Segment2& s : segments) {
    const double len = std::hypot(s.x1 - s.x0, s.r1 - s.r0);
    const int samples = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int i = 0; i <= samples; ++i) {
      const double t = static_cast<double>(i) / samples;
      const double x = s.x0 + t * (s.x1 - s.x0), r = s.r0 + t * (s.r1 - s.r0);
      if (counted(x)) deviation = std::max(deviation, distanceToChain(chain, x, r));
    }
  }
  // And the other way: from the union's surface to the true one. Inscribed spheres leave the
  // envelope's creases inside the body, and there the gap is the bump depth of model.md
  // section 2 (rho - sqrt(rho^2 - d^2/4) for a cylinder), deeper than the distance from the
  // true surface to the nearest sphere (sqrt(rho^2 + d^2/4) - rho).
  return std::max(deviation, envelopeToBoundary(segments, chain, step, counted));
}

}  // namespace

double chainDeviation(const RevolutionProfile& profile, const SphereChain& chain) {
  return deviationOf(profile, chain, false);
}

double chainSideDeviation(const RevolutionProfile& profile, const SphereChain& chain) {
  return deviationOf(profile, chain, true);
}

ChainFit chainFromProfile(const RevolutionProfile& profile, int sphereCount) {
  validateProfile(profile);
  if (sphereCount < 1 || sphereCount > kMaxChainSpheres)
    throw std::invalid_argument("sphere count must be between 1 and " +
                                std::to_string(kMaxChainSpheres));
  const std::vector<Segment2> segments = boundarySegments(profile);
  const double x0 = profile.points.front().x, x1 = profile.points.back().x;
  const double cell = (x1 - x0) / sphereCount;
  std::vector<ChainSphere> spheres;
  spheres.reserve(sphereCount);
  for (int k = 0; k < sphereCount; ++k) {
    const double x = x0 + (k + 0.5) * cell;
    double rho = std::numeric_limits<double>::infinity();
    for (const Segment2& s : segments) rho = std::min(rho, distanceToSegment(x, 0.0, s));
    // A centre on a point where the profile touches the axis (an interior r = 0) inscribes
    // nothing; that part of the body is thinner than any sphere, and the deviation says so.
    if (rho > 0.0) spheres.push_back({x, rho});
  }
  if (spheres.empty()) throw std::invalid_argument("profile admits no inscribed sphere");
  ChainFit fit;
  fit.chain = makeSphereChain(std::move(spheres));
  fit.maxDeviation = chainDeviation(profile, fit.chain);
  fit.sideDeviation = chainSideDeviation(profile, fit.chain);
  return fit;
}

ChainFit chainFromProfileTolerance(const RevolutionProfile& profile, double tolerance) {
  validateProfile(profile);
  if (!std::isfinite(tolerance) || tolerance <= 0.0)
    throw std::invalid_argument("tolerance must be positive and finite");
  // Exponential search for a count that meets the tolerance, then bisection for the fewest.
  // The deviation falls with N but not strictly monotonically, so the answer is the fewest
  // that bisection finds, and is always verified.
  // A rim or step of the profile (a convex corner off the axis) is out of reach of spheres
  // centred on the axis: there the deviation stalls whatever N. Three doublings in a row that
  // each gain less than 10% say so, and the search stops with that figure instead of running
  // on to kMaxChainSpheres.
  int hi = 1;
  ChainFit best = chainFromProfile(profile, hi);
  int stalled = 0;
  while (best.sideDeviation > tolerance) {
    auto unreachable = [&](const std::string& why) {
      char figure[64];
      std::snprintf(figure, sizeof figure, "%.3g m", best.sideDeviation);
      // The tolerance as given (shortest round trip): std::to_string's "%f" wrote 1e-300 as
      // 0.000000.
      char given[32];
      const auto written = std::to_chars(given, given + sizeof given, tolerance);
      return std::invalid_argument("tolerance " + std::string(given, written.ptr) +
                                   " m cannot be met: " +
                                   why + " (" + figure + " with " + std::to_string(hi) +
                                   " spheres)");
    };
    if (hi >= kMaxChainSpheres)
      throw unreachable("it needs more than " + std::to_string(kMaxChainSpheres) + " spheres");
    if (stalled >= 3)
      throw unreachable("the deviation stalls at a rim or step of the profile that spheres "
                        "centred on the axis cannot reach");
    hi = std::min(2 * hi, kMaxChainSpheres);
    ChainFit next = chainFromProfile(profile, hi);
    stalled = (hi >= 16 && next.sideDeviation > 0.9 * best.sideDeviation) ? stalled + 1 : 0;
    best = std::move(next);
  }
  int lo = hi / 2;  // fails (or is 0)
  while (hi - lo > 1) {
    const int mid = lo + (hi - lo) / 2;
    ChainFit fit = chainFromProfile(profile, mid);
    if (fit.sideDeviation <= tolerance) {
      hi = mid;
      best = std::move(fit);
    } else {
      lo = mid;
    }
  }
  return best;
}

namespace {

// Three-point Gauss-Legendre on [a, b]: exact for polynomials up to degree 5, which covers
// r^4 and r^2 x^2 when r is linear (profile segments) or r^2 quadratic (sphere caps).
template <class F>
void integrateGauss3(double a, double b, F&& f) {
  static constexpr std::array<double, 3> node = {-0.7745966692414834, 0.0, 0.7745966692414834};
  static constexpr std::array<double, 3> weight = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  for (int i = 0; i < 3; ++i) f(mid + half * node[i], half * weight[i]);
}

// Moments about a reference abscissa inside the body, not about x = 0: the parallel-axis step
// I = I_ref - V (x_c - ref)^2 then cancels only the body's own size, not its offset from the
// origin (about x = 0, a small body far out would lose (offset / size)^2 of its digits).
struct RevolutionMoments {
  explicit RevolutionMoments(double referenceX) : reference(referenceX) {}
  double reference;
  double volume = 0.0, firstMoment = 0.0, axialR4 = 0.0, secondMomentX = 0.0;
  void add(double x, double r2, double w) {
    const double u = x - reference;
    volume += w * r2;
    firstMoment += w * r2 * u;
    axialR4 += w * r2 * r2;
    secondMomentX += w * r2 * u * u;
  }
  RevolutionMassProperties finish() const {
    const double pi = 3.14159265358979323846;
    RevolutionMassProperties m;
    m.volume = pi * volume;
    const double centroidU = firstMoment / volume;
    m.centroidX = reference + centroidU;
    // Disc slices: dIxx = (pi/2) r^4 dx, dIyy = (pi/4) r^4 dx + pi r^2 u^2 dx (about the reference).
    m.axialInertia = 0.5 * pi * axialR4;
    const double transverseAtReference = 0.25 * pi * axialR4 + pi * secondMomentX;
    m.transverseInertia = transverseAtReference - m.volume * centroidU * centroidU;
    return m;
  }
};

}  // namespace

RevolutionMassProperties revolutionMassProperties(const RevolutionProfile& profile) {
  validateProfile(profile);
  const auto& p = profile.points;
  RevolutionMoments moments(0.5 * (p.front().x + p.back().x));
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const double dx = p[i + 1].x - p[i].x;
    if (dx <= 0.0) continue;
    integrateGauss3(p[i].x, p[i + 1].x, [&](double x, double w) {
      const double r = p[i].r + (x - p[i].x) / dx * (p[i + 1].r - p[i].r);
      moments.add(x, r * r, w);
    });
  }
  return moments.finish();
}

RevolutionMassProperties chainMassProperties(const SphereChain& chain) {
  // Between breakpoints the envelope r^2(x) = max_k (rho_k^2 - (x - x_k)^2) is one sphere's
  // quadratic, so Gauss3 is exact there. Breakpoints: sphere ends and the crossings of every
  // two spheres whose axial extents overlap.
  const std::vector<double> cuts = envelopeBreakpoints(chain);
  RevolutionMoments moments(0.5 * (cuts.front() + cuts.back()));
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    if (!(cuts[i + 1] > cuts[i])) continue;
    integrateGauss3(cuts[i], cuts[i + 1], [&](double x, double w) {
      const double r = envelopeRadius(chain, x);
      moments.add(x, r * r, w);
    });
  }
  return moments.finish();
}

}  // namespace scatter
