// scatter_accuracy: the geometry-comparison report of issue 4. Every model of the submunition
// (bench/accuracy_models.h) against the exact reference (bench/accuracy_reference.h) on the
// scenario families of bench/accuracy_cases.h; writes the generated part of docs/accuracy.md
// and docs/accuracy-pareto.svg. Run through scripts/accuracy (the one documented command):
//   scatter_accuracy [--markdown docs/accuracy.md] [--svg docs/accuracy-pareto.svg]
//                    [--per-family 48] [--rounds 9] [--quick]
// Without --markdown the tables go to stdout. Timing: each round times every model over all
// cases once, the models' order rotated between rounds so that load on the shared machine
// falls on all of them alike; the time per query is the median over rounds.
#include <benchmark/benchmark.h>
#include <sys/utsname.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bench/accuracy_models.h"
#include "bench/accuracy_stats.h"
#include "bench/accuracy_svg.h"
#include "geometry/sphere_chain.h"

namespace scatter::accuracy {
namespace {

struct Options {
  std::string markdown, svg;
  int perFamily = 48;
  int rounds = 9;
  bool quick = false;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--markdown") o.markdown = value();
    else if (arg == "--svg") o.svg = value();
    else if (arg == "--per-family") o.perFamily = std::stoi(value());
    else if (arg == "--rounds") o.rounds = std::stoi(value());
    else if (arg == "--quick") o.quick = true;
    else throw std::invalid_argument("unknown argument " + arg);
  }
  if (o.perFamily < 2 || o.rounds < 1) throw std::invalid_argument("--per-family >= 2, --rounds >= 1");
  return o;
}

// Median over rounds of the time per query (us), all models timed in each round.
std::vector<double> timeModels(const std::vector<Model>& models, const std::vector<ContactCase>& cases,
                               int rounds) {
  using Clock = std::chrono::steady_clock;
  std::vector<std::vector<double>> samples(models.size());
  for (int r = 0; r < rounds; ++r) {
    for (std::size_t k = 0; k < models.size(); ++k) {
      const std::size_t i = (k + static_cast<std::size_t>(r) * 7) % models.size();
      long queries = 0;
      const auto start = Clock::now();
      double elapsed = 0.0;
      do {  // at least 10 ms per sample, whole passes over the cases
        for (const ContactCase& c : cases) {
          auto contact = models[i].contact(c);
          benchmark::DoNotOptimize(contact);
        }
        queries += static_cast<long>(cases.size());
        elapsed = std::chrono::duration<double>(Clock::now() - start).count();
      } while (elapsed < 10e-3);
      samples[i].push_back(1e6 * elapsed / static_cast<double>(queries));
    }
  }
  std::vector<double> median;
  for (auto& s : samples) median.push_back(quantile(s, 0.5));
  return median;
}

std::string fmt(const char* format, double v) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}
std::string percent(double v) { return fmt(v < 0.01 ? "%.2g%%" : "%.3g%%", 100.0 * v); }
std::string mm(double v) { return fmt("%.3g", 1e3 * v); }
std::string deg(double v) { return fmt("%.3g", v); }

std::string machine() {
  utsname u{};
  uname(&u);
  std::string cpu = "unknown CPU";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return std::string(u.sysname) + " " + u.machine + ", " + cpu + ", " +
         std::to_string(std::thread::hardware_concurrency()) + " hardware threads";
}

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return buf;
}

const char* colourOf(ModelKind k) {
  switch (k) {
    case ModelKind::kChain: return "#1f77b4";
    case ModelKind::kChainTolerance: return "#17becf";
    case ModelKind::kMesh: return "#d62728";
    case ModelKind::kPrimitive: return "#ff7f0e";
    case ModelKind::kCanal: return "#2ca02c";
  }
  return "#000";
}

struct Result {
  const Model* model;
  ErrorSummary all;
  std::map<std::string, ErrorSummary> byFamily;
  double timeUs = 0;
};

constexpr double kGoalNormalDeg = 0.1, kGoalImpulse = 1e-3, kGoalTimeUs = 5.0;

// Every family's cases whose two touching points both lie beyond the flat base's end zone
// (x >= the base radius from the base, as revolution_profile.h's side deviation counts): the
// surface an on-axis sphere family can reach.
const std::string kBeyondEndZone = "beyond the base's end zone";

// The p95 normal error of the FCL meshes at cost `timeUs`, interpolated in log-log between
// the meshes that bracket it, or the cheapest (dearest) mesh's figure beyond their range. Only
// meshes that find at least 95% of the contacts count: a coarse mesh that touches in a few
// lucky poses (a ring vertex on the contact line) reports a small error over those alone.
// `family` empty: all families pooled.
const ErrorSummary& summaryOf(const Result& r, const std::string& family) {
  return family.empty() ? r.all : r.byFamily.at(family);
}

double meshNormalAtCost(const std::vector<Result>& results, double timeUs, const std::string& family = "") {
  std::vector<std::pair<double, double>> meshes;
  for (const Result& r : results) {
    const ErrorSummary& s = summaryOf(r, family);
    if (r.model->kind == ModelKind::kMesh && s.found >= 0.95 && std::isfinite(s.normalP95))
      meshes.push_back({r.timeUs, s.normalP95});
  }
  std::sort(meshes.begin(), meshes.end());
  if (meshes.empty()) return std::nan("");
  if (timeUs <= meshes.front().first) return meshes.front().second;
  for (std::size_t i = 0; i + 1 < meshes.size(); ++i)
    if (timeUs <= meshes[i + 1].first) {
      const double f = std::log(timeUs / meshes[i].first) / std::log(meshes[i + 1].first / meshes[i].first);
      return std::exp(std::log(meshes[i].second) + f * std::log(meshes[i + 1].second / meshes[i].second));
    }
  return meshes.back().second;
}

std::string report(const std::vector<Result>& results, const Options& o, int caseCount) {
  std::ostringstream md;
  md << "Generated " << utcNow() << " on " << machine() << ", by `scripts/accuracy`"
     << (o.quick ? " (--quick)" : "") << ": " << caseCount << " cases (" << o.perFamily
     << " per family), depth " << kDepth * 1e3 << " mm, CR " << kRestitution << ", "
     << o.rounds << " timing rounds. The times are medians of rounds on a shared machine: "
     << "compare ratios within one run, not absolute figures between runs.\n\n";

  md << "### All families pooled\n\n"
     << "Errors against the exact reference: point (mm), normal (degrees) and depth (mm) over the "
        "cases where the model finds a contact; impulse G, velocity change and rate change over all "
        "cases (a missed contact counts 100%). Deviation: the model surface's largest distance from "
        "the true one (mm; a bound for meshes).\n\n"
     << "| model | elements | deviation mm | found | point med | point p95 | normal med | normal p95 "
        "| normal max | depth med | impulse med | impulse p95 | velocity p95 | rate p95 | us/query |\n"
     << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Result& r : results) {
    const ErrorSummary& s = r.all;
    md << "| " << r.model->name << " | " << r.model->elements << " | "
       << (r.model->deviation >= 0 ? mm(r.model->deviation) : "-") << " | " << percent(s.found) << " | "
       << mm(s.pointMedian) << " | " << mm(s.pointP95) << " | " << deg(s.normalMedian) << " | "
       << deg(s.normalP95) << " | " << deg(s.normalMax) << " | " << mm(s.depthMedian) << " | "
       << percent(s.impulseMedian) << " | " << percent(s.impulseP95) << " | " << percent(s.velocityP95)
       << " | " << percent(s.rateP95) << " | " << fmt("%.3g", r.timeUs) << " |\n";
  }

  md << "\n### Beyond the base's end zone\n\n"
     << "The cases of every family whose touching points both lie at least one base radius "
        "(22 mm) from the flat base: the surface a family of spheres centred on the axis can "
        "reach (model.md section 2; revolution_profile.h's side deviation leaves the same zone "
        "out). "
     << summaryOf(results.front(), kBeyondEndZone).cases << " of " << caseCount << " cases.\n\n"
     << "| model | found | point med | point p95 | normal med | normal p95 | normal max | impulse med "
        "| impulse p95 | velocity p95 | rate p95 | us/query |\n"
     << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Result& r : results) {
    const ErrorSummary& s = summaryOf(r, kBeyondEndZone);
    md << "| " << r.model->name << " | " << percent(s.found) << " | " << mm(s.pointMedian) << " | "
       << mm(s.pointP95) << " | " << deg(s.normalMedian) << " | " << deg(s.normalP95) << " | "
       << deg(s.normalMax) << " | " << percent(s.impulseMedian) << " | " << percent(s.impulseP95) << " | "
       << percent(s.velocityP95) << " | " << percent(s.rateP95) << " | " << fmt("%.3g", r.timeUs) << " |\n";
  }

  md << "\n### By family: normal p95 (degrees) / impulse p95\n\n| model |";
  for (Family f : kFamilies) md << " " << familyName(f) << " |";
  md << "\n|---|";
  for (std::size_t i = 0; i < std::size(kFamilies); ++i) md << "---:|";
  md << "\n";
  for (const Result& r : results) {
    md << "| " << r.model->name << " |";
    for (Family f : kFamilies) {
      const ErrorSummary& s = r.byFamily.at(familyName(f));
      md << " " << deg(s.normalP95) << " / " << percent(s.impulseP95) << " |";
    }
    md << "\n";
  }

  // Convergence orders over the asymptotic range of each kind.
  struct Series {
    std::vector<double> p, deviation, depth, normal, impulse, point;
  };
  std::map<ModelKind, Series> series;
  for (const Result& r : results) {
    const ModelKind k = r.model->kind;
    if (k == ModelKind::kPrimitive || k == ModelKind::kChainTolerance || k == ModelKind::kCanal) continue;
    // The asymptotic range: from where the models find most contacts.
    if ((k == ModelKind::kChain && r.model->parameter < 32) || (k == ModelKind::kMesh && r.model->parameter < 24))
      continue;
    Series& s = series[k];
    s.p.push_back(r.model->parameter);
    s.deviation.push_back(r.model->deviation);
    s.depth.push_back(r.all.depthMedian);
    s.normal.push_back(r.all.normalMedian);
    s.impulse.push_back(r.all.impulseMedian);
    s.point.push_back(r.all.pointMedian);
  }
  md << "\n### Convergence orders\n\n"
     << "Least-squares slope of log(median error) on log(parameter): error ~ N^-p for chains (N "
        ">= 32 spheres), ~ n^-p for n x n meshes (n >= 24). The canal has no resolution on this body "
        "(rho(s) is exact on its segments and on the ogive's arc), so no order: its error is what "
        "its fixed deviation leaves.\n\n"
     << "| model | range | deviation | depth | normal | point | impulse | predicted |\n"
     << "|---|---|---:|---:|---:|---:|---:|---|\n";
  for (const auto& [kind, s] : series) {
    const bool tol = kind == ModelKind::kCanal;
    const auto [lo, hi] = std::minmax_element(s.p.begin(), s.p.end());
    std::string predicted;
    if (kind == ModelKind::kChain)
      predicted = "deviation and depth 2 (bump d^2/(8 rho), d = L/N); normal 1 (the bump's slope d/(2 rho))";
    else if (kind == ModelKind::kMesh)
      predicted = "deviation and depth 2 (chord sagitta r (1 - cos(pi/n))); normal 1 (facet turn pi/n)";
    else
      predicted = "-";
    md << "| " << kindName(kind) << " | " << (tol ? fmt("%.0e", *lo) : fmt("%.0f", *lo)) << " .. "
       << (tol ? fmt("%.0e", *hi) : fmt("%.0f", *hi)) << " | "
       << fmt("%.2f", convergenceOrder(s.p, s.deviation, tol)) << " | "
       << fmt("%.2f", convergenceOrder(s.p, s.depth, tol)) << " | "
       << fmt("%.2f", convergenceOrder(s.p, s.normal, tol)) << " | "
       << fmt("%.2f", convergenceOrder(s.p, s.point, tol)) << " | "
       << fmt("%.2f", convergenceOrder(s.p, s.impulse, tol)) << " | " << predicted << " |\n";
  }

  md << "\n### Sphere chains against the bump-depth formula (model.md section 2)\n\n"
     << "Spacing d = L/N with L = 0.30 m; bump b = rho - sqrt(rho^2 - d^2/4) at the cylinder's "
        "rho = 0.03 m. A contact between two chains lies between 0 and 2 b shallower than the true "
        "one (each surface dips by up to b between spheres), so the median depth error should be "
        "of order b.\n\n"
     << "The bump's steepest slope, asin(d/(2 rho)), is the scale of the normal error.\n\n"
     << "| N | d mm | bump b mm | d^2/(8 rho) mm | deviation mm | found | median depth error mm | "
        "depth error / b | slope asin(d/(2 rho)) deg | median normal error deg |\n"
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Result& r : results) {
    if (r.model->kind != ModelKind::kChain) continue;
    const double d = meshgen::kLength / r.model->parameter;
    const double b = bumpDepth(meshgen::kRadius, d);
    md << "| " << r.model->parameter << " | " << mm(d) << " | " << mm(b) << " | "
       << mm(d * d / (8 * meshgen::kRadius)) << " | " << mm(r.model->deviation) << " | "
       << percent(r.all.found) << " | " << mm(r.all.depthMedian) << " | "
       << fmt("%.2f", r.all.depthMedian / b) << " | "
       << deg(std::asin(std::min(1.0, d / (2 * meshgen::kRadius))) * 180.0 / meshgen::kPi) << " | "
       << deg(r.all.normalMedian) << " |\n";
  }

  md << "\n### The issue's goal\n\n"
     << "Goal: normal within " << kGoalNormalDeg << " degree and impulse within "
     << 100 * kGoalImpulse << "% in under " << kGoalTimeUs
     << " us per pair, with normals at least 10x better than FCL's meshes at equal cost. "
        "Held here to the 95th percentile over all families, with every contact found. The mesh "
        "figure at equal cost is the FCL meshes' p95 normal error interpolated (log-log) at the "
        "model's time, over the meshes that find at least 95% of the contacts, or the cheapest of "
        "those where the model is cheaper than all of them (which favours the meshes).\n\n"
     << "| model | normal p95 | impulse p95 | us/query | found | mesh's p95 normal at equal cost / model's | meets |\n"
     << "|---|---:|---:|---:|---:|---:|---|\n";
  std::vector<std::string> meeting;
  for (const Result& r : results) {
    const ErrorSummary& s = r.all;
    const double meshNormal = meshNormalAtCost(results, r.timeUs);
    const double gain = meshNormal / s.normalP95;
    const bool accurate = s.found == 1.0 && s.normalP95 <= kGoalNormalDeg && s.impulseP95 <= kGoalImpulse;
    const bool fast = r.timeUs < kGoalTimeUs;
    const bool better = r.model->kind != ModelKind::kMesh && gain >= 10.0;
    const bool meets = accurate && fast && better;
    if (meets) meeting.push_back(r.model->name);
    if (!(s.normalP95 < 1.0 || fast)) continue;  // the near misses and the fast ones
    md << "| " << r.model->name << " | " << deg(s.normalP95) << " | " << percent(s.impulseP95) << " | "
       << fmt("%.3g", r.timeUs) << " | " << percent(s.found) << " | "
       << (r.model->kind == ModelKind::kMesh ? "-" : fmt("%.3gx", gain)) << " | "
       << (meets ? "**yes**" : (accurate ? "accurate, not fast" : (fast ? "fast, not accurate" : "no")))
       << " |\n";
  }
  md << "\n**Verdict over all " << caseCount << " cases: ";
  if (meeting.empty()) {
    md << "the goal is not met by any model measured in this run** (by family, and beyond the "
          "base's end zone, below).\n";
  } else {
    md << "met by ";
    for (std::size_t i = 0; i < meeting.size(); ++i) md << (i ? ", " : "") << meeting[i];
    md << ".**\n";
  }
  md << "\nBy family (the same test on each family's cases; the models that meet it, else the "
        "one with the smallest p95 normal error among those under "
     << kGoalTimeUs << " us):\n\n| family | meets the goal | best under " << kGoalTimeUs
     << " us: normal p95 / impulse p95 / us |\n|---|---|---|\n";
  std::vector<std::string> verdictRows;
  for (Family f : kFamilies) verdictRows.push_back(familyName(f));
  verdictRows.push_back(kBeyondEndZone);
  for (const std::string& family : verdictRows) {
    std::vector<std::string> names;
    const Result* best = nullptr;
    for (const Result& r : results) {
      const ErrorSummary& s = summaryOf(r, family);
      if (!(r.timeUs < kGoalTimeUs) || s.found < 1.0) continue;
      if (!best || s.normalP95 < summaryOf(*best, family).normalP95) best = &r;
      const double gain = meshNormalAtCost(results, r.timeUs, family) / s.normalP95;
      if (s.normalP95 <= kGoalNormalDeg && s.impulseP95 <= kGoalImpulse && r.model->kind != ModelKind::kMesh &&
          gain >= 10.0)
        names.push_back(r.model->name);
    }
    md << "| " << (family == kBeyondEndZone ? "**all families, " + family + "** (" +
                                                  std::to_string(summaryOf(results.front(), family).cases) + " cases)"
                                            : family)
       << " | ";
    if (names.empty()) md << "none";
    for (std::size_t i = 0; i < names.size(); ++i) md << (i ? ", " : "") << names[i];
    md << " | ";
    if (best) {
      const ErrorSummary& s = summaryOf(*best, family);
      md << best->model->name << ": " << deg(s.normalP95) << " / " << percent(s.impulseP95) << " / "
         << fmt("%.3g", best->timeUs);
    } else {
      md << "no model finds every contact";
    }
    md << " |\n";
  }
  md << "\n![error against cost](accuracy-pareto.svg)\n";
  return md.str();
}

std::string plot(const std::vector<Result>& results) {
  PlotPanel normal{"Normal p95 (deg), beyond the base's end zone", "normal error p95, degrees", {}, kGoalNormalDeg};
  PlotPanel impulse{"Impulse p95 (%), beyond the base's end zone", "impulse error p95, %", {}, 100 * kGoalImpulse};
  PlotPanel impulseAll{"Impulse p95 (%), all cases", "impulse error p95, %", {}, 100 * kGoalImpulse};
  for (const Result& r : results) {
    std::string label = r.model->name;
    for (const char* prefix : {"chain ", "mesh ", "FCL "})
      if (label.rfind(prefix, 0) == 0) label = label.substr(std::string(prefix).size());
    if (label.rfind("tol=", 0) == 0) label = label.substr(0, label.find(' '));
    const std::string colour = colourOf(r.model->kind);
    const ErrorSummary& beyond = r.byFamily.at(kBeyondEndZone);
    // A model that misses contacts has its normal error over the few it finds: a ring, off
    // the front. Its impulse error counts the misses, so it stays a dot there.
    normal.points.push_back({r.timeUs, beyond.normalP95, label, colour, beyond.found < 0.95});
    impulse.points.push_back({r.timeUs, 100 * beyond.impulseP95, label, colour, false});
    impulseAll.points.push_back({r.timeUs, 100 * r.all.impulseP95, label, colour, false});
  }
  std::string svg = svgPlot({normal, impulse, impulseAll}, kGoalTimeUs);
  std::string legend;
  int column = 0;
  for (ModelKind k : {ModelKind::kChain, ModelKind::kChainTolerance, ModelKind::kMesh, ModelKind::kPrimitive,
                      ModelKind::kCanal}) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "<circle cx=\"%d\" cy=\"%d\" r=\"4\" fill=\"%s\"/><text x=\"%d\" y=\"%d\">%s</text>\n",
                  80 + 120 * column, 36, colourOf(k), 88 + 120 * column, 40, kindName(k));
    legend += buf;
    ++column;
  }
  legend += "<text x=\"700\" y=\"40\">ring: finds under 95% of the contacts (its normal error is over "
            "those it finds); dashed: Pareto front; green: the issue's goal</text>\n";
  svg.insert(svg.rfind("</svg>"), legend);
  return svg;
}

void replaceGenerated(const std::string& path, const std::string& generated) {
  const std::string begin = "<!-- BEGIN GENERATED by scripts/accuracy -->";
  const std::string end = "<!-- END GENERATED -->";
  std::string text;
  {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  const auto b = text.find(begin), e = text.find(end);
  const std::string block = begin + "\n" + generated + end;
  if (b == std::string::npos || e == std::string::npos || e < b)
    text += "\n" + block + "\n";
  else
    text = text.substr(0, b) + block + text.substr(e + end.size());
  // Written to a temporary and renamed: nothing partial on disk.
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error("cannot replace " + path);
}

void writeFile(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error("cannot replace " + path);
}

int run(const Options& o) {
  const RevolutionBody body = submunitionBody();
  const BodyMass mass = bodyMass(body);
  std::vector<ContactCase> cases;
  for (Family f : kFamilies) {
    std::vector<ContactCase> some = familyCases(body, mass.centroidX, f, o.perFamily);
    cases.insert(cases.end(), some.begin(), some.end());
  }
  std::vector<Collision> reference;
  for (const ContactCase& c : cases) reference.push_back(referenceCollision(c, mass));

  ModelOptions mo;
  if (o.quick) {
    mo.chainCounts = {8, 16, 32, 64};
    mo.chainTolerances = {1e-4};
    mo.meshTessellations = {8, 16, 32};
    mo.meshFirstContact = {16};
  }
  std::cerr << "scatter_accuracy: building models\n";
  const std::vector<Model> models = submunitionModels(body, mo);
  std::vector<Result> results;
  for (const Model& m : models) {
    std::cerr << "  errors: " << m.name << "\n";
    Result r{&m, {}, {}, 0.0};
    std::vector<CaseErrors> all;
    std::map<std::string, std::vector<CaseErrors>> byFamily;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      const CaseErrors e = caseErrors(cases[i], mass, reference[i], m.contact(cases[i]));
      all.push_back(e);
      byFamily[cases[i].family].push_back(e);
      if (std::min(cases[i].touchXA, cases[i].touchXB) >= meshgen::kBaseRadius)
        byFamily[kBeyondEndZone].push_back(e);
    }
    r.all = summarise(all);
    for (auto& [family, errors] : byFamily) r.byFamily[family] = summarise(errors);
    results.push_back(std::move(r));
  }
  std::cerr << "scatter_accuracy: timing " << models.size() << " models, " << o.rounds << " rounds\n";
  const std::vector<double> times = timeModels(models, cases, o.rounds);
  for (std::size_t i = 0; i < results.size(); ++i) results[i].timeUs = times[i];

  const std::string md = report(results, o, static_cast<int>(cases.size()));
  if (o.markdown.empty()) std::cout << md;
  else replaceGenerated(o.markdown, md);
  if (!o.svg.empty()) writeFile(o.svg, plot(results));
  return 0;
}

}  // namespace
}  // namespace scatter::accuracy

int main(int argc, char** argv) {
  try {
    return scatter::accuracy::run(scatter::accuracy::parse(argc, argv));
  } catch (const std::exception& e) {
    std::cerr << "scatter_accuracy: " << e.what() << "\n";
    return 2;
  }
}
