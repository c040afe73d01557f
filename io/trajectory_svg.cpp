#include "io/trajectory_svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace scatter::io {
namespace {

// Body colours; red is kept for the collision markers.
constexpr std::array<const char*, 9> kPalette = {"#1f77b4", "#ff7f0e", "#2ca02c",
                                                 "#9467bd", "#8c564b", "#e377c2",
                                                 "#7f7f7f", "#bcbd22", "#17becf"};
constexpr const char* kMarkerColour = "#d62728";

// A chain drawn with more circles than this is subsampled (evenly along the chain): the picture
// stays small and its silhouette is still readable.
constexpr int kMaxCirclesPerBody = 240;

std::string px(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f", v);
  return buffer;
}

std::string label(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v == 0.0 ? 0.0 : v);  // no "-0"
  return buffer;
}

std::string escapeXml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// 1, 2 or 5 times a power of ten, giving about `target` intervals over `span`.
double niceStep(double span, int target) {
  const double raw = span / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * magnitude >= raw) return m * magnitude;
  return 10.0 * magnitude;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void add(double v, double r) {
    add(v - r);
    add(v + r);
  }
  double span() const { return hi - lo; }
  void growTo(double span) {
    if (this->span() >= span) return;
    const double mid = 0.5 * (lo + hi);
    lo = mid - 0.5 * span;
    hi = mid + 0.5 * span;
  }
};

}  // namespace

TrajectoryPicture::TrajectoryPicture(const Scene& scene, double duration)
    : scene_(scene), duration_(duration), paths_(scene.bodies.size()) {}

void TrajectoryPicture::onOutput(double time, std::span<const BodyState> states) {
  std::vector<Point> now(states.size());
  for (std::size_t i = 0; i < states.size(); ++i)
    now[i] = {states[i].positionInertial.x(), states[i].positionInertial.z()};

  if (outputs_ % stride_ == 0) {
    times_.push_back(time);
    for (std::size_t i = 0; i < now.size(); ++i) paths_[i].push_back(now[i]);
    if (times_.size() >= 2 * kMaxPathPoints) {
      // Keep the even-numbered points: the stored ones stay evenly spaced in outputs.
      auto halve = [](auto& v) {
        std::size_t kept = 0;
        for (std::size_t k = 0; k < v.size(); k += 2) v[kept++] = v[k];
        v.resize(kept);
      };
      halve(times_);
      for (auto& path : paths_) halve(path);
      stride_ *= 2;
    }
  }
  ++outputs_;
  latest_.emplace(time, std::move(now));

  // Outline instants k * duration / 4; one snapshot serves every instant it reaches.
  bool due = false;
  const double slack = 1e-9 * duration_;
  while (nextInstant_ < kInstants && time >= duration_ * nextInstant_ / (kInstants - 1) - slack) {
    ++nextInstant_;
    due = true;
  }
  if (due) snapshots_.push_back({time, std::vector<BodyState>(states.begin(), states.end())});
}

void TrajectoryPicture::onCollisions(double, const CollisionReport& report) {
  std::vector<bool> marked(report.contacts.size(), false);
  for (const AppliedImpulse& imp : report.impulses) {
    if (marked[imp.contactIndex]) continue;
    marked[imp.contactIndex] = true;
    const Vec3& p = report.contacts[imp.contactIndex].pointInertial;
    if (markers_.size() < kMaxMarkers)
      markers_.push_back({p.x(), p.z()});
    else
      ++markersDropped_;
  }
}

std::string TrajectoryPicture::svg() const {
  // Which spheres of each body to draw.
  std::vector<std::vector<int>> drawn(scene_.bodies.size());
  for (std::size_t i = 0; i < scene_.bodies.size(); ++i) {
    const int n = scene_.bodies[i].shape->chain.size();
    const int count = std::min(n, kMaxCirclesPerBody);  // 0 for a mesh
    for (int k = 0; k < count; ++k)
      drawn[i].push_back(count == n ? k
                                    : static_cast<int>(std::lround(static_cast<double>(k) *
                                                                   (n - 1) / (count - 1))));
  }
  // A chain's spheres in the x-z plane; a body with no chain (a mesh) by its bounding sphere.
  auto circles = [&](const Snapshot& snap, std::size_t i, auto&& emit) {
    const Shape& shape = *scene_.bodies[i].shape;
    const BodyState& s = snap.states[i];
    const Mat3 rotation = rotationBodyToInertial(s);
    if (shape.model != ElementModel::kSphereChain || shape.chain.size() == 0) {
      const Vec3 c = s.positionInertial + rotation * shape.boundingSphere.centerBody;
      emit(c.x(), c.z(), shape.boundingSphere.radius);
      return;
    }
    const Vec3 origin = s.positionInertial + rotation * shape.chainOriginBody;
    const Vec3 axis = rotation * shape.chainFrameBody.col(0);
    for (int k : drawn[i]) {
      const Vec3 c = origin + shape.chain.x[k] * axis;
      emit(c.x(), c.z(), shape.chain.radius[k]);
    }
  };

  // Extent of everything drawn, padded, then equal scales on both axes.
  Range xr, zr;
  for (const auto& path : paths_)
    for (const Point& p : path) xr.add(p.x), zr.add(p.z);
  if (latest_)
    for (const Point& p : latest_->second) xr.add(p.x), zr.add(p.z);
  for (const Snapshot& snap : snapshots_)
    for (std::size_t i = 0; i < scene_.bodies.size(); ++i)
      circles(snap, i, [&](double x, double z, double r) { xr.add(x, r), zr.add(z, r); });
  for (const Point& p : markers_) xr.add(p.x), zr.add(p.z);
  if (!(xr.span() >= 0.0)) xr = {-1.0, 1.0};
  if (!(zr.span() >= 0.0)) zr = {-1.0, 1.0};
  const double size = std::max({xr.span(), zr.span(), 1e-9});
  xr.growTo(1e-3 * size);
  zr.growTo(1e-3 * size);
  const double pad = 0.04 * std::max(xr.span(), zr.span());
  xr.lo -= pad, xr.hi += pad, zr.lo -= pad, zr.hi += pad;

  const double maxW = 960.0, maxH = 560.0, minW = 320.0, minH = 180.0;
  const double scale = std::min(maxW / xr.span(), maxH / zr.span());
  xr.growTo(minW / scale);
  zr.growTo(minH / scale);
  const double plotW = xr.span() * scale, plotH = zr.span() * scale;
  const double left = 80.0, top = 50.0, right = 30.0, bottom = 60.0;
  const double legendLine = 20.0;
  const double legendTop = top + plotH + bottom;
  const double width = left + plotW + right;
  const double height =
      legendTop + legendLine * static_cast<double>(scene_.bodies.size() + 2) + 10.0;
  auto X = [&](double x) { return left + (x - xr.lo) * scale; };
  auto Z = [&](double z) { return top + (zr.hi - z) * scale; };

  std::string out;
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + px(width) + "\" height=\"" +
         px(height) + "\" viewBox=\"0 0 " + px(width) + " " + px(height) +
         "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  out += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  out += "<text x=\"" + px(left) + "\" y=\"24\" font-size=\"15\">" + escapeXml(scene_.name) +
         ": paths in the x-z plane (x right, z up, equal scales)</text>\n";

  // Grid, ticks and labels.
  out += "<g stroke=\"#e0e0e0\" stroke-width=\"1\">\n";
  const double xStep = niceStep(xr.span(), 8), zStep = niceStep(zr.span(), 6);
  std::string labels;
  for (double k = std::ceil(xr.lo / xStep); k * xStep <= xr.hi; k += 1.0) {
    const double x = X(k * xStep);
    out += "<line x1=\"" + px(x) + "\" y1=\"" + px(top) + "\" x2=\"" + px(x) + "\" y2=\"" +
           px(top + plotH) + "\"/>\n";
    labels += "<text x=\"" + px(x) + "\" y=\"" + px(top + plotH + 16) +
              "\" text-anchor=\"middle\">" + label(k * xStep) + "</text>\n";
  }
  for (double k = std::ceil(zr.lo / zStep); k * zStep <= zr.hi; k += 1.0) {
    const double z = Z(k * zStep);
    out += "<line x1=\"" + px(left) + "\" y1=\"" + px(z) + "\" x2=\"" + px(left + plotW) +
           "\" y2=\"" + px(z) + "\"/>\n";
    labels += "<text x=\"" + px(left - 6) + "\" y=\"" + px(z + 4) + "\" text-anchor=\"end\">" +
              label(k * zStep) + "</text>\n";
  }
  out += "</g>\n" + labels;
  out += "<rect x=\"" + px(left) + "\" y=\"" + px(top) + "\" width=\"" + px(plotW) +
         "\" height=\"" + px(plotH) + "\" fill=\"none\" stroke=\"black\"/>\n";
  out += "<text x=\"" + px(left + 0.5 * plotW) + "\" y=\"" + px(top + plotH + 36) +
         "\" text-anchor=\"middle\">x (m)</text>\n";
  out += "<text x=\"20\" y=\"" + px(top + 0.5 * plotH) +
         "\" text-anchor=\"middle\" transform=\"rotate(-90 20 " + px(top + 0.5 * plotH) +
         ")\">z (m)</text>\n";

  // Outlines: a group's opacity applies to the union, so overlapping circles stay one shade.
  for (const Snapshot& snap : snapshots_)
    for (std::size_t i = 0; i < scene_.bodies.size(); ++i) {
      out += "<g fill=\"" + std::string(kPalette[i % kPalette.size()]) + "\" opacity=\"0.35\">";
      circles(snap, i, [&](double x, double z, double r) {
        out +=
            "<circle cx=\"" + px(X(x)) + "\" cy=\"" + px(Z(z)) + "\" r=\"" + px(r * scale) + "\"/>";
      });
      out += "</g>\n";
    }

  // Paths.
  for (std::size_t i = 0; i < scene_.bodies.size(); ++i) {
    out += "<polyline fill=\"none\" stroke=\"" + std::string(kPalette[i % kPalette.size()]) +
           "\" stroke-width=\"1.5\" points=\"";
    for (const Point& p : paths_[i]) out += px(X(p.x)) + "," + px(Z(p.z)) + " ";
    if (latest_ && (times_.empty() || latest_->first != times_.back())) {
      const Point& p = latest_->second[i];
      out += px(X(p.x)) + "," + px(Z(p.z));
    }
    out += "\"/>\n";
  }

  // Impulse points.
  out += "<g fill=\"none\" stroke=\"" + std::string(kMarkerColour) + "\" stroke-width=\"1.5\">";
  for (const Point& p : markers_)
    out += "<circle cx=\"" + px(X(p.x)) + "\" cy=\"" + px(Z(p.z)) + "\" r=\"3\"/>";
  out += "</g>\n";

  // Legend.
  double y = legendTop;
  for (std::size_t i = 0; i < scene_.bodies.size(); ++i, y += legendLine) {
    out += "<rect x=\"" + px(left) + "\" y=\"" + px(y - 10) +
           "\" width=\"24\" height=\"10\" fill=\"" + kPalette[i % kPalette.size()] + "\"/>";
    out += "<text x=\"" + px(left + 32) + "\" y=\"" + px(y) + "\">" +
           escapeXml(scene_.bodies[i].name) + "</text>\n";
  }
  out += "<circle cx=\"" + px(left + 12) + "\" cy=\"" + px(y - 5) +
         "\" r=\"3\" fill=\"none\" stroke=\"" + kMarkerColour + "\" stroke-width=\"1.5\"/>";
  std::string markerText = "points where impulses were applied (" +
                           std::to_string(markers_.size() + markersDropped_) + ")";
  if (markersDropped_ > 0) markerText += ", first " + std::to_string(markers_.size()) + " drawn";
  out += "<text x=\"" + px(left + 32) + "\" y=\"" + px(y) + "\">" + markerText + "</text>\n";
  y += legendLine;
  std::string instants = "outlines at t =";
  for (std::size_t k = 0; k < snapshots_.size(); ++k)
    instants += (k ? ", " : " ") + label(snapshots_[k].time);
  out += "<text x=\"" + px(left) + "\" y=\"" + px(y) + "\">" + instants + " s</text>\n";
  out += "</svg>\n";
  return out;
}

}  // namespace scatter::io
