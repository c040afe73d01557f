// The Pareto plot of the accuracy report: error against cost on log-log axes, one panel per
// error measure, every model a point coloured by kind, and the Pareto front (the least error
// reached at each cost) as a step line. Plain SVG, no library.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace scatter::accuracy {

struct PlotPoint {
  double cost = 0;   // us per query
  double error = 0;  // in the panel's unit
  std::string label;
  std::string colour;
  bool hollow = false;  // drawn as a ring and left off the Pareto front
};

struct PlotPanel {
  std::string title, yLabel;
  std::vector<PlotPoint> points;
  double goal = 0;  // horizontal goal line (0: none)
};

inline std::string svgPlot(const std::vector<PlotPanel>& panels, double costGoal) {
  const double w = 520, h = 440, left = 70, right = 20, top = 60, bottom = 50;
  std::string out;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" "
                "font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
                w * static_cast<double>(panels.size()), h);
  out += buf;
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const PlotPanel& panel = panels[p];
    const double ox = w * static_cast<double>(p);
    double cmin = 1e30, cmax = 0, emin = 1e30, emax = 0;
    for (const PlotPoint& q : panel.points) {
      if (!(q.cost > 0 && q.error > 0) || !std::isfinite(q.error)) continue;
      cmin = std::min(cmin, q.cost), cmax = std::max(cmax, q.cost);
      emin = std::min(emin, q.error), emax = std::max(emax, q.error);
    }
    if (panel.goal > 0) emin = std::min(emin, panel.goal), emax = std::max(emax, panel.goal);
    cmin = std::min(cmin, costGoal), cmax = std::max(cmax, costGoal);
    const double lc0 = std::floor(std::log10(cmin)), lc1 = std::ceil(std::log10(cmax));
    const double le0 = std::floor(std::log10(emin) - 0.3), le1 = std::ceil(std::log10(emax) + 0.1);
    auto X = [&](double c) { return ox + left + (std::log10(c) - lc0) / (lc1 - lc0) * (w - left - right); };
    auto Y = [&](double e) { return top + (le1 - std::log10(e)) / (le1 - le0) * (h - top - bottom); };
    std::snprintf(buf, sizeof buf, "<text x=\"%.1f\" y=\"20\" font-size=\"13\" font-weight=\"bold\">%s</text>\n",
                  ox + left, panel.title.c_str());
    out += buf;
    for (double d = lc0; d <= lc1; ++d) {
      std::snprintf(buf, sizeof buf,
                    "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>"
                    "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">1e%.0f</text>\n",
                    X(std::pow(10, d)), top, X(std::pow(10, d)), h - bottom, X(std::pow(10, d)),
                    h - bottom + 15, d);
      out += buf;
    }
    for (double d = le0; d <= le1; ++d) {
      std::snprintf(buf, sizeof buf,
                    "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>"
                    "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">1e%.0f</text>\n",
                    ox + left, Y(std::pow(10, d)), ox + w - right, Y(std::pow(10, d)), ox + left - 5,
                    Y(std::pow(10, d)) + 4, d);
      out += buf;
    }
    std::snprintf(buf, sizeof buf,
                  "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">time per query (us)</text>\n"
                  "<text transform=\"translate(%.1f,%.1f) rotate(-90)\" text-anchor=\"middle\">%s</text>\n",
                  ox + left + 0.5 * (w - left - right), h - 12, ox + 18, top + 0.5 * (h - top - bottom),
                  panel.yLabel.c_str());
    out += buf;
    // Goal region: error below the goal at a cost below the goal cost.
    if (panel.goal > 0) {
      std::snprintf(buf, sizeof buf,
                    "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"#2a2\" opacity=\"0.12\"/>\n",
                    X(std::pow(10, lc0)), Y(panel.goal), X(costGoal) - X(std::pow(10, lc0)),
                    h - bottom - Y(panel.goal));
      out += buf;
    }
    // Pareto front: sort by cost, keep running minimum of error.
    std::vector<PlotPoint> sorted;
    for (const PlotPoint& q : panel.points)
      if (q.cost > 0 && q.error > 0 && std::isfinite(q.error)) sorted.push_back(q);
    std::sort(sorted.begin(), sorted.end(), [](const PlotPoint& a, const PlotPoint& b) { return a.cost < b.cost; });
    std::string path;
    double best = 1e300;
    for (const PlotPoint& q : sorted) {
      if (q.hollow || q.error >= best) continue;
      std::snprintf(buf, sizeof buf, "%s%.1f,%.1f ", path.empty() ? "" : "", X(q.cost),
                    best < 1e300 ? Y(best) : Y(q.error));
      path += buf;
      std::snprintf(buf, sizeof buf, "%.1f,%.1f ", X(q.cost), Y(q.error));
      path += buf;
      best = q.error;
    }
    if (!path.empty()) {
      std::snprintf(buf, sizeof buf, "%.1f,%.1f", X(std::pow(10, lc1)), Y(best));
      path += buf;
      out += "<polyline fill=\"none\" stroke=\"#444\" stroke-dasharray=\"4,3\" points=\"" + path + "\"/>\n";
    }
    for (const PlotPoint& q : sorted) {
      std::snprintf(buf, sizeof buf,
                    "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3.5\" %s=\"%s\" fill-opacity=\"%s\"/>"
                    "<text x=\"%.1f\" y=\"%.1f\" font-size=\"8\" fill=\"%s\">%s</text>\n",
                    X(q.cost), Y(q.error), q.hollow ? "fill=\"none\" stroke" : "fill",
                    q.colour.c_str(), q.hollow ? "0" : "1", X(q.cost) + 4, Y(q.error) - 3,
                    q.colour.c_str(), q.label.c_str());
      out += buf;
    }
  }
  out += "</svg>\n";
  return out;
}

}  // namespace scatter::accuracy
