#include "io/scene.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>
#include <unordered_map>
#include <nlohmann/json.hpp>
#include <utility>

#include "geometry/canal_surface.h"
#include "geometry/revolution_profile.h"
#include "geometry/sphere_chain.h"
#include "core/mesh_body.h"
#include "core/simulation.h"
#include "io/mesh_import.h"
#include "io/number_format.h"

namespace scatter::io {
namespace {

using Json = nlohmann::json;

// |q| may differ from 1 by this much and still be a unit quaternion written with round-off
// (nine printed digits); it is then normalised. Beyond it the input is a mistake.
constexpr double kUnitQuaternionTolerance = 1e-9;

// A run of more steps than this is a typo (duration and time_step swapped, a unit slip), not a
// simulation anyone waits for; it would also overflow the step counter's double arithmetic.
constexpr double kMaxSteps = 1e10;

// A scene of 10^6 sphere bodies is 176-240 MB of JSON; it reads in about 8 s and 0.8 GB (the
// text and the bodies: each body's document is dropped once read). A file much bigger than
// that is most likely the wrong file (or a device that never ends), and reading it whole would
// be the hang the contract forbids. (The cap was 64 MiB,
// which kept 10^6-body scenes, issue 5's scale, from the command line.)
constexpr std::size_t kMaxSceneBytes = std::size_t{512} << 20;

// Messages stay one short line even when they quote input.
std::string clip(std::string s, std::size_t limit = 60) {
  for (char& c : s)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  if (s.size() > limit) s = s.substr(0, limit) + "...";
  return s;
}

std::string describe(const Json& v) {
  switch (v.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::boolean:
      return v.get<bool>() ? "true" : "false";
    case Json::value_t::string:
      return "the string " + clip(v.dump());
    case Json::value_t::array:
      return "an array";
    case Json::value_t::object:
      return "an object";
    default:
      if (v.is_number()) return clip(v.dump());
      return v.type_name();
  }
}

std::string field(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string element(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

// Validating reader: every accessor names the key it reads, and failures carry the body name
// once it is known.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  const std::string& file() const { return file_; }

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const {
    throw InputError(file_, key, body_, problem);
  }
  void setBody(std::string name) { body_ = std::move(name); }

  const Json* find(const Json& object, const char* key) const {
    const auto it = object.find(key);
    return it == object.end() ? nullptr : &*it;
  }
  const Json& require(const Json& object, const std::string& path, const char* key) const {
    const Json* v = find(object, key);
    if (!v) fail(field(path, key), "missing");
    return *v;
  }

  double number(const Json& v, const std::string& key) const {
    if (!v.is_number()) fail(key, "must be a number, got " + describe(v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(key, "must be finite, got " + formatDouble(d));
    return d;
  }
  double positive(const Json& v, const std::string& key) const {
    const double d = number(v, key);
    if (!(d > 0.0)) fail(key, "must be positive, got " + formatDouble(d));
    return d;
  }
  std::string string(const Json& v, const std::string& key) const {
    if (!v.is_string()) fail(key, "must be a string, got " + describe(v));
    return v.get<std::string>();
  }
  const Json& array(const Json& v, const std::string& key, const char* what) const {
    if (!v.is_array()) fail(key, std::string("must be ") + what + ", got " + describe(v));
    return v;
  }
  const Json& object(const Json& v, const std::string& key) const {
    if (!v.is_object()) fail(key, "must be an object, got " + describe(v));
    return v;
  }
  // `key()` names the value: formed only for a message (a body's four vectors took 16 strings
  // of their keys, a quarter of the time a body took to read).
  template <int N, class Key>
  Eigen::Matrix<double, N, 1> vectorAt(const Json& v, const Key& key, const char* what) const {
    if (!v.is_array() || v.size() != N)
      fail(key(), std::string("must be ") + what + " (an array of " + std::to_string(N) +
                      " numbers), got " +
                      (v.is_array() ? "an array of " + std::to_string(v.size()) : describe(v)));
    Eigen::Matrix<double, N, 1> out;
    for (int k = 0; k < N; ++k) {
      const Json& c = v[k];
      if (c.is_number() && std::isfinite(c.get<double>())) {
        out(k) = c.get<double>();
        continue;
      }
      out(k) = number(c, element(key(), k));  // fails, naming the element
    }
    return out;
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vector(const Json& v, const std::string& key,
                                     const char* what) const {
    return vectorAt<N>(v, [&] { return key; }, what);
  }
  Vec3 optionalVec3(const Json& object, const std::string& path, const char* key) const {
    const Json* v = find(object, key);
    return v ? Vec3(vectorAt<3>(*v, [&] { return field(path, key); }, "[x, y, z]")) : Vec3::Zero();
  }

 private:
  std::string file_;
  std::string body_;
};

// --- Parse errors: where they happened -----------------------------------------------------

// Replays a failed parse through nlohmann's SAX interface to learn the JSON path and position
// of the failure: the DOM parser reports no path, and no position at all for a number that
// overflows to infinity (1e999), which nlohmann rejects with out_of_range.406.
class FailureLocator : public nlohmann::json_sax<Json> {
 public:
  bool failed = false;
  std::size_t tokenStart = 0;  // byte offset of the offending token
  std::string path, message;

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override {
    stack_.push_back({false, 0, {}});
    return true;
  }
  bool key(string_t& k) override {
    stack_.back().key = k;
    return true;
  }
  bool end_object() override {
    stack_.pop_back();
    return value();
  }
  bool start_array(std::size_t) override {
    stack_.push_back({true, 0, {}});
    return true;
  }
  bool end_array() override {
    stack_.pop_back();
    return value();
  }
  explicit FailureLocator(const std::string& text) : text_(text) {}

  bool parse_error(std::size_t position, const std::string& lastToken,
                   const nlohmann::detail::exception& ex) override {
    failed = true;
    message = ex.what();
    tokenStart = offendingTokenStart(position, lastToken);
    path = currentPath();
    // Drop nlohmann's "[json.exception.parse_error.101] " and "parse error at line 4, column
    // 0: " (where it stopped reading; the reader reports where the offending token began).
    if (const auto close = message.find("] ");
        message.rfind("[json.exception", 0) == 0 && close != std::string::npos)
      message = message.substr(close + 2);
    if (message.rfind("parse error", 0) == 0)
      if (const auto colon = message.find(": "); colon != std::string::npos)
        message = message.substr(colon + 2);
    return false;
  }

 private:
  struct Frame {
    bool isArray;
    std::size_t index;  // completed elements so far: the index of the one being read
    std::string key;
  };
  std::vector<Frame> stack_;
  const std::string& text_;

  // Where the token that failed begins. `position` is just past it (bytes read so far).
  // nlohmann's lexer restarts its token text only at a string or a number, so `lastToken`
  // runs from the last string or number through the failing token: its start is the
  // failing token's start only when that token is a string or a number. A structural
  // character is the last byte read; a literal is its own length back; an invalid literal is
  // the run of letters that ends at (or just before) the byte that broke it.
  std::size_t offendingTokenStart(std::size_t position, const std::string& lastToken) const {
    const std::size_t end = std::min(position, text_.size());
    const auto back = [&](std::size_t n) { return end > n ? end - n : 0; };
    const auto unexpected = [&](const char* what) {
      return message.find(std::string("unexpected ") + what) != std::string::npos;
    };
    if (unexpected("end of input")) return text_.size();
    if (unexpected("'")) return back(1);  // '[', '{', ']', '}', ':' or ','
    if (unexpected("true literal") || unexpected("null literal")) return back(4);
    if (unexpected("false literal")) return back(5);
    if (message.find("invalid literal") != std::string::npos && end > 0) {
      const auto letter = [](char c) { return c >= 'a' && c <= 'z'; };
      std::size_t i = end - 1;  // the byte that broke the literal
      if (!letter(text_[i]) && i > 0) --i;
      while (i > 0 && letter(text_[i - 1])) --i;
      return i;
    }
    // A string or a number: the whole of lastToken, where nlohmann writes a control
    // character as "<U+000A>" (8 characters for 1).
    std::size_t raw = lastToken.size();
    for (std::size_t at = lastToken.find("<U+"); at != std::string::npos;
         at = lastToken.find("<U+", at + 1))
      raw = raw >= 7 ? raw - 7 : 0;
    return back(raw);
  }

  bool value() {
    if (!stack_.empty() && stack_.back().isArray) ++stack_.back().index;
    return true;
  }
  std::string currentPath() const {
    std::string p;
    for (const Frame& f : stack_) p = f.isArray ? element(p, f.index) : field(p, f.key);
    return p;
  }
};

// 1-based line and column of byte `offset` in `text`.
std::pair<std::size_t, std::size_t> lineColumn(const std::string& text, std::size_t offset) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

[[noreturn]] void throwParseFailure(const std::string& text, const std::string& file,
                                    const std::string& domMessage) {
  FailureLocator locator(text);
  Json::sax_parse(text, &locator, nlohmann::detail::input_format_t::json, false);
  std::string problem = "JSON does not parse";
  if (!locator.failed) {
    problem += ": " + clip(domMessage, 160);
  } else {
    const auto [line, column] = lineColumn(text, locator.tokenStart);
    problem += " at line " + std::to_string(line) + ", column " + std::to_string(column) + ": ";
    problem += locator.message.find("number overflow") != std::string::npos
                   ? "number out of range (it would be infinite): " + clip(locator.message, 80)
                   : clip(locator.message, 160);
  }
  // The path into a deeply nested value (an unclosed "[[[[..." of 10^5 levels) would make a
  // line of 300 KB: its two ends are what locates it.
  std::string path = locator.path;
  if (path.size() > 120) path = path.substr(0, 60) + "..." + path.substr(path.size() - 50);
  throw InputError(file, path, "", problem);
}

// --- Geometry and mass ---------------------------------------------------------------------

struct GeometryInput {
  std::string type;
  SphereChain chain;        // x as given in the file
  double sphereRadius = 0;  // type "sphere"
  RevolutionProfile profile;
  std::optional<double> deviation, sideDeviation;
  // type "mesh": the body (axes moved to the centroid when closed) and the element model's
  // shape, the mesh's own or its sphere chain ("model": "chain").
  std::shared_ptr<const MeshBody> meshBody;
  std::shared_ptr<const Shape> meshShape;
  bool meshClosed = false;
  // The element model ("chain", "canal" or "mesh", after "auto" chose); a revolution's canal.
  std::string model = "chain";
  std::optional<CanalSurface> canal;
  std::optional<double> canalDeviation;
};

// "model": "auto" (issue 4 item 3): the cheapest element model that meets the tolerance.
// Error orders: a chain's surface deviation falls as N^-2 (the bump depth d^2/(8 rho) of
// model.md section 2, d = L/N), so a tolerance t needs N ~ L/sqrt(8 rho t) spheres; the
// canal's deviation does not depend on a resolution (only corners and the band by a flat
// end's rim, where no chain does better: the chain is inside the canal), so whenever a chain
// meets t the canal does too. Costs per near-contact pair of two 0.30 m submunitions (CPU
// time, medians of 9; bench/canal_bench.cpp, scatter_canal_bench, 2026-12-14, the shared
// 2-core AMD EPYC VM; docs/performance.md):
//   chain  N = 4: 24 ns, 12: 60 ns, 32: 236 ns, 64: 938 ns, 128: 3.06 us (N^1.7 from 64 on)
//   canal  2.19 us, flat in t (flat-end strips included);  FCL mesh-mesh 16 x 18: 79 us
// and in branch h5-compare's docs/accuracy.md (its own harness, same day): chain N = 96:
// 1.49 us, N = 128: 3.66 us. On that power law the chain is the cheaper up to N = 105 here
// (between 96 and 128 there): auto takes the chain when at most kAutoChainMaxSpheres spheres
// meet t, else the canal; a mesh that is not a body of revolution stays a mesh (nothing else
// fits it). Beyond the deviation the canal gains further: the chain's normal error falls
// only as N^-1 (docs/accuracy.md on h5-compare: 3.7 degrees at the 95th percentile for
// N = 96, the canal's 2e-13 degrees).
constexpr int kAutoChainMaxSpheres = 96;

// Meshes read so far in this scene, by resolved path and scale: a file is imported, checked
// and given its mass properties once however many bodies or geometries use it.
using MeshCache = std::map<std::pair<std::string, double>, std::shared_ptr<const MeshBody>>;

BvhKind readBvhKind(const Reader& in, const Json& g, const std::string& gpath) {
  const Json* v = in.find(g, "bvh");
  if (!v) return BvhKind::kObbRss;
  const std::string key = field(gpath, "bvh");
  const std::string name = in.string(*v, key);
  if (name == "obbrss") return BvhKind::kObbRss;
  if (name == "rss") return BvhKind::kRss;
  if (name == "kios") return BvhKind::kIos;
  in.fail(key, "unknown bounding volume " + clip(Json(name).dump()) + " (expected obbrss, rss or kios)");
}

// The geometry's own `tolerance`, else the scene's top-level one (key "tolerance"), else none.
struct ToleranceInput {
  std::optional<double> value;
  std::string key;  // the key it came from, for messages
};
ToleranceInput readTolerance(const Reader& in, const Json& g, const std::string& gpath,
                             std::optional<double> sceneTolerance) {
  ToleranceInput out;
  if (const Json* t = in.find(g, "tolerance")) {
    out.key = field(gpath, "tolerance");
    out.value = in.positive(*t, out.key);
  } else if (sceneTolerance) {
    out.key = "tolerance";
    out.value = sceneTolerance;
  } else {
    out.key = field(gpath, "tolerance");
  }
  return out;
}

void readMeshGeometry(const Reader& in, const Json& g, const std::string& gpath, MeshCache& meshes,
                      std::optional<double> sceneTolerance, GeometryInput& geo) {
  const std::string fileKey = field(gpath, "file");
  const std::string relative = in.string(in.require(g, gpath, "file"), fileKey);
  if (relative.empty()) in.fail(fileKey, "is empty");
  const std::filesystem::path path =
      std::filesystem::path(in.file()).parent_path() / std::filesystem::path(relative);
  const Json* scaleJson = in.find(g, "scale");
  const double scale = scaleJson ? in.positive(*scaleJson, field(gpath, "scale")) : 1.0;
  const BvhKind bvh = readBvhKind(in, g, gpath);

  auto& body = meshes[{path.lexically_normal().string(), scale}];
  bool closed = true;
  if (!body) {
    ImportedMesh imported;
    try {
      imported = importMesh(path, scale, fileKey);
    } catch (const InputError& e) {
      // The mesh's own problem, said as a problem of this scene's key.
      in.fail(fileKey, e.file() + ": " + e.problem());
    }
    closed = imported.watertight();
    if (closed) {
      try {
        body = std::make_shared<const MeshBody>(makeMeshBody(std::move(imported.mesh), bvh));
      } catch (const std::invalid_argument& e) {
        in.fail(fileKey, path.string() + ": " + e.what());
      }
    } else {
      // Open: no volume, so no centroid; the body origin stays at the mesh's own origin.
      auto open = std::make_shared<MeshBody>();
      open->shape = makeMeshShape(std::move(imported.mesh), Mat3::Identity(), bvh);
      body = open;
    }
  }
  closed = body->unitDensity.volume > 0.0;
  geo.meshBody = body;
  geo.meshClosed = closed;

  const Json* modelJson = in.find(g, "model");
  const std::string modelKey = field(gpath, "model");
  const std::string model = modelJson ? in.string(*modelJson, modelKey) : std::string("mesh");
  auto meshItself = [&] {
    geo.model = "mesh";
    // Another BVH kind of the same file shares its triangles (no second copy).
    geo.meshShape = bvh == body->shape->bvhKind
                        ? body->shape
                        : makeMeshShape(body->shape->mesh, body->principal.axes, bvh);
  };
  if (model == "mesh") {
    if (in.find(g, "tolerance"))
      in.fail(field(gpath, "tolerance"),
              "applies to \"model\": \"chain\", \"canal\" or \"auto\" only");
    meshItself();
    return;
  }
  if (model != "chain" && model != "canal" && model != "auto")
    in.fail(modelKey, "unknown model " + clip(Json(model).dump()) +
                          " (expected mesh, chain, canal or auto)");
  if (!closed) {
    if (model == "auto") return meshItself();  // only the mesh itself fits an open mesh
    in.fail(modelKey, "a " + model + " needs a closed mesh (this one is open)");
  }
  const ToleranceInput tolerance = readTolerance(in, g, gpath, sceneTolerance);
  if (!tolerance.value)
    in.fail(tolerance.key, "missing: \"model\": \"" + model +
                               "\" needs a tolerance (m), here or at the scene's top level");
  auto useChain = [&] {
    const MeshChainFit fit = makeMeshChain(*body, *tolerance.value);
    geo.model = "chain";
    geo.meshShape = fit.shape;
    geo.chain = fit.fit.chain;
    geo.deviation = fit.fit.maxDeviation;
    geo.sideDeviation = fit.fit.sideDeviation;
  };
  auto useCanal = [&](const MeshCanalFit& fit) {
    geo.model = "canal";
    geo.meshShape = fit.shape;
    geo.canalDeviation = fit.sideDeviation;
  };
  try {
    if (model == "chain") return useChain();
    if (model == "canal") return useCanal(makeMeshCanal(*body, *tolerance.value));
    // auto: a mesh that is not a body of revolution stays a mesh; otherwise the rule above.
    std::optional<MeshCanalFit> canal;
    try {
      canal = makeMeshCanal(*body, *tolerance.value);
    } catch (const std::invalid_argument& e) {
      if (std::string(e.what()).find("not a body of revolution") != std::string::npos)
        return meshItself();
      throw;
    }
    if (chainFromProfile(canal->profile, kAutoChainMaxSpheres).sideDeviation <= *tolerance.value) {
      useChain();
      if (geo.chain.size() <= kAutoChainMaxSpheres) return;
    }
    useCanal(*canal);
    geo.chain = SphereChain();
    geo.deviation.reset();
    geo.sideDeviation.reset();
  } catch (const std::invalid_argument& e) {
    in.fail(modelKey, e.what());
  }
}

SphereChain shiftedChain(const SphereChain& chain, double shift) {
  std::vector<ChainSphere> spheres;
  spheres.reserve(chain.x.size());
  for (int k = 0; k < chain.size(); ++k) spheres.push_back({chain.x[k] + shift, chain.radius[k]});
  return makeSphereChain(std::move(spheres));
}

std::vector<std::pair<double, double>> pairList(const Reader& in, const Json& v,
                                                const std::string& key, const char* what) {
  in.array(v, key, "an array of [x, r] pairs");
  if (v.empty()) in.fail(key, std::string("is empty (") + what + ")");
  std::vector<std::pair<double, double>> out;
  out.reserve(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Eigen::Vector2d p = in.vector<2>(v[k], element(key, k), "[x, r]");
    out.emplace_back(p(0), p(1));
  }
  return out;
}

// Revolution chains: building one costs about N^2 (the deviation check samples the surface
// at a fraction of the smallest sphere, and each sample looks at the spheres within reach):
// 1024 spheres take about half a second, 4096 several seconds. io bounds N so that reading a
// scene never hangs; finer chains than these are a different tool's job.
constexpr int kMaxExplicitSpheres = 4096;
constexpr int kMaxToleranceSpheres = 1024;

// chainFromProfileTolerance (the fewest equally spaced spheres whose side deviation is at most
// `tolerance`), with a bound on its cost. Geometry's own search stops where the deviation
// stalls (a rim or step of the profile), but a tolerance that is merely tiny would have it
// double on towards kMaxChainSpheres, which takes hours. So first the same doubling, stopped
// at kMaxToleranceSpheres; only a count that is reachable goes to geometry, whose doubling
// then ends at the same count (or at the same stall, which it reports).
ChainFit fitToTolerance(const Reader& in, const RevolutionProfile& profile, double tolerance,
                        const std::string& key) {
  int n = 1;
  double deviation = chainFromProfile(profile, n).sideDeviation;
  int stalled = 0;  // as geometry counts it
  while (deviation > tolerance && stalled < 3) {
    if (n >= kMaxToleranceSpheres)
      in.fail(key, "tolerance " + formatDouble(tolerance) + " m needs more than " +
                       std::to_string(kMaxToleranceSpheres) + " spheres (deviation " +
                       formatDouble(deviation) +
                       " m at that count); give spheres instead, or a larger tolerance");
    n *= 2;
    const double next = chainFromProfile(profile, n).sideDeviation;
    stalled = (n >= 16 && next > 0.9 * deviation) ? stalled + 1 : 0;
    deviation = next;
  }
  try {
    return chainFromProfileTolerance(profile, tolerance);
  } catch (const std::invalid_argument& e) {
    in.fail(key, e.what());
  }
}

GeometryInput readGeometry(const Reader& in, const Json& body, const std::string& path,
                           MeshCache& meshes, std::optional<double> sceneTolerance) {
  const std::string gpath = field(path, "geometry");
  const Json& g = in.object(in.require(body, path, "geometry"), gpath);
  GeometryInput geo;
  const std::string typeKey = field(gpath, "type");
  geo.type = in.string(in.require(g, gpath, "type"), typeKey);

  if (geo.type == "sphere") {
    geo.sphereRadius = in.positive(in.require(g, gpath, "radius"), field(gpath, "radius"));
    geo.chain = makeSingleSphere(geo.sphereRadius);
  } else if (geo.type == "sphere_chain") {
    const std::string key = field(gpath, "spheres");
    const auto spheres =
        pairList(in, in.require(g, gpath, "spheres"), key, "a chain needs a sphere");
    std::vector<ChainSphere> chain;
    for (std::size_t k = 0; k < spheres.size(); ++k) {
      if (!(spheres[k].second > 0.0))
        in.fail(element(element(key, k), 1),
                "sphere radius must be positive, got " + formatDouble(spheres[k].second));
      chain.push_back({spheres[k].first, spheres[k].second});
    }
    geo.chain = makeSphereChain(std::move(chain));
  } else if (geo.type == "revolution") {
    const std::string key = field(gpath, "profile");
    const auto points =
        pairList(in, in.require(g, gpath, "profile"), key, "a profile needs points");
    for (std::size_t k = 0; k < points.size(); ++k) {
      if (points[k].second < 0.0)
        in.fail(element(element(key, k), 1),
                "profile radius must not be negative, got " + formatDouble(points[k].second));
      if (k > 0 && points[k].first < points[k - 1].first)
        in.fail(element(element(key, k), 0), "profile x must not decrease (got " +
                                                 formatDouble(points[k].first) + " after " +
                                                 formatDouble(points[k - 1].first) + ")");
      geo.profile.points.push_back({points[k].first, points[k].second});
    }
    try {
      validateProfile(geo.profile);
    } catch (const std::invalid_argument& e) {
      in.fail(key, e.what());
    }
    const Json* count = in.find(g, "spheres");
    if (count && in.find(g, "tolerance"))
      in.fail(field(gpath, "spheres"), "give either spheres or tolerance, not both");
    const std::string modelKey = field(gpath, "model");
    const Json* modelJson = in.find(g, "model");
    const std::string model = modelJson ? in.string(*modelJson, modelKey) : std::string("chain");
    if (model != "chain" && model != "canal" && model != "auto")
      in.fail(modelKey, "unknown model " + clip(Json(model).dump()) +
                            " (expected chain, canal or auto)");
    if (model != "chain" && count)
      in.fail(field(gpath, "spheres"), "applies to \"model\": \"chain\" only (a " + model +
                                           " is held to a tolerance: give tolerance instead)");
    const ToleranceInput tolerance = readTolerance(in, g, gpath, sceneTolerance);
    if (!count && !tolerance.value)
      in.fail(model == "chain" ? field(gpath, "spheres") : tolerance.key,
              model == "chain"
                  ? "missing: give spheres (a count) or tolerance (m), or a top-level tolerance"
                  : "missing: \"model\": \"" + model +
                        "\" needs a tolerance (m), here or at the scene's top level");
    // The canal to the tolerance, with geometry's refusal said as this key's problem.
    auto canalFit = [&] {
      try {
        return canalFromProfile(geo.profile, *tolerance.value);
      } catch (const std::invalid_argument& e) {
        in.fail(tolerance.key, e.what());
      }
    };
    bool chain = model == "chain";
    if (model == "auto")
      chain = chainFromProfile(geo.profile, kAutoChainMaxSpheres).sideDeviation <= *tolerance.value;
    if (!chain) {
      geo.model = "canal";
      geo.canal = canalFit();
      geo.canalDeviation = geo.canal->sideDeviation;
      return geo;
    }
    ChainFit fit;
    if (count) {
      const std::string ckey = field(gpath, "spheres");
      if (!count->is_number_integer())
        in.fail(ckey, "must be an integer sphere count, got " + describe(*count));
      const auto n = count->get<std::int64_t>();
      if (n < 1 || n > kMaxExplicitSpheres)
        in.fail(ckey, "must be between 1 and " + std::to_string(kMaxExplicitSpheres) + ", got " +
                          std::to_string(n));
      try {
        fit = chainFromProfile(geo.profile, static_cast<int>(n));
      } catch (const std::invalid_argument& e) {
        in.fail(ckey, e.what());
      }
    } else {
      fit = fitToTolerance(in, geo.profile, *tolerance.value, tolerance.key);
    }
    if (model == "auto" && fit.chain.size() > kAutoChainMaxSpheres) {
      geo.model = "canal";
      geo.canal = canalFit();
      geo.canalDeviation = geo.canal->sideDeviation;
      return geo;
    }
    geo.chain = std::move(fit.chain);
    geo.deviation = fit.maxDeviation;
    geo.sideDeviation = fit.sideDeviation;
  } else if (geo.type == "mesh") {
    readMeshGeometry(in, g, gpath, meshes, sceneTolerance, geo);
  } else {
    in.fail(typeKey, "unknown geometry type " + clip(Json(geo.type).dump()) +
                         " (expected sphere, sphere_chain, revolution or mesh)");
  }
  return geo;
}

Mat3 readInertia(const Reader& in, const Json& v, const std::string& key) {
  const char* form = "[Ixx, Iyy, Izz] or a 3x3 array";
  if (!v.is_array() || v.size() != 3)
    in.fail(key, std::string("must be ") + form + ", got " + describe(v));
  Mat3 inertia = Mat3::Zero();
  if (v[0].is_array()) {
    for (std::size_t row = 0; row < 3; ++row)
      inertia.row(row) =
          in.vector<3>(v[row], element(key, row), "a row of the 3x3 inertia").transpose();
  } else {
    inertia.diagonal() = in.vector<3>(v, key, form);
  }
  if (auto problem = inertiaProblem(inertia)) in.fail(key, *problem);
  return inertia;
}

struct MassInput {
  MassProperties mass;
  double shift = 0.0;
};

MassInput readMass(const Reader& in, const Json& body, const std::string& path,
                   const GeometryInput& geo) {
  const Json* mass = in.find(body, "mass");
  const Json* inertia = in.find(body, "inertia");
  const Json* density = in.find(body, "density");
  MassInput out;
  if (density) {
    if (mass || inertia)
      in.fail(field(path, "density"), "give either density or mass and inertia, not both");
    const double rho = in.positive(*density, field(path, "density"));
    double m = 0.0;
    Mat3 I = Mat3::Zero();
    if (geo.type == "sphere") {
      const double r = geo.sphereRadius;
      m = rho * (4.0 / 3.0) * 3.14159265358979323846 * r * r * r;
      I.diagonal().setConstant(0.4 * m * r * r);
    } else if (geo.type == "mesh") {
      // The mesh's exact mass properties, also for its chain model: the chain only stands in
      // for the surface.
      if (!geo.meshClosed)
        in.fail(field(path, "density"),
                "the mesh is open (not watertight), so it has no volume: give mass and inertia");
      m = rho * geo.meshBody->unitDensity.volume;
      I = rho * geo.meshBody->unitDensity.inertiaAboutCentroid;
    } else {
      const RevolutionMassProperties p = geo.type == "revolution"
                                             ? revolutionMassProperties(geo.profile)
                                             : chainMassProperties(geo.chain);
      m = rho * p.volume;
      I.diagonal() << rho * p.axialInertia, rho * p.transverseInertia, rho * p.transverseInertia;
      out.shift = -p.centroidX;
    }
    try {
      out.mass = makeMassProperties(m, I);
    } catch (const std::invalid_argument& e) {
      in.fail(field(path, "density"), std::string("gives no valid mass properties: ") + e.what());
    }
    return out;
  }
  if (!mass && !inertia) in.fail(field(path, "mass"), "missing: give mass and inertia, or density");
  if (!mass) in.fail(field(path, "mass"), "missing (inertia is given, so mass is needed too)");
  const double m = in.positive(*mass, field(path, "mass"));
  // makeMassProperties refuses it too, but the key to name is this one.
  if (!std::isnormal(m))
    in.fail(field(path, "mass"), "is too small to invert (subnormal), got " + formatDouble(m));
  if (!inertia)
    in.fail(field(path, "inertia"), "missing (mass is given, so inertia is needed too)");
  const Mat3 I = readInertia(in, *inertia, field(path, "inertia"));
  try {
    out.mass = makeMassProperties(m, I);
  } catch (const std::invalid_argument& e) {
    in.fail(field(path, "inertia"), e.what());
  }
  return out;
}

// Body names are CSV fields of trajectory.csv and collisions.csv, written unquoted.
std::optional<std::string> nameProblem(const std::string& name) {
  if (name.empty()) return "must not be empty";
  for (unsigned char c : name)
    if (c == ',' || c == '"' || c < 0x20 || c == 0x7f)
      return "must not contain commas, quotes or control characters (it is a CSV field)";
  return std::nullopt;
}

// Bodies with the same geometry share one chain fit and one Shape (core/shape.h: identical
// bodies hold one shared_ptr), and a chain to a tolerance is searched for once.
struct ShapeCache {
  std::map<std::string, GeometryInput> geometries;  // by the geometry object's text
  MeshCache meshes;
  std::map<std::pair<std::string, double>, std::shared_ptr<const Shape>> shapes;  // and shift
};

SceneBody readBody(Reader& in, const Json& v, const std::string& path, ShapeCache& cache,
                   std::optional<double> sceneTolerance) {
  in.setBody("");
  in.object(v, path);
  SceneBody body;
  const std::string nameKey = field(path, "name");
  body.name = in.string(in.require(v, path, "name"), nameKey);
  if (auto problem = nameProblem(body.name)) in.fail(nameKey, *problem);
  in.setBody(body.name);

  const Json* geometryJson = in.find(v, "geometry");
  const std::string geometryKey = geometryJson ? geometryJson->dump() : std::string();
  auto cached = cache.geometries.find(geometryKey);
  if (cached == cache.geometries.end())
    cached = cache.geometries
                 .emplace(geometryKey, readGeometry(in, v, path, cache.meshes, sceneTolerance))
                 .first;
  const GeometryInput& geo = cached->second;
  const MassInput mass = readMass(in, v, path, geo);
  body.geometryType = geo.type;
  body.mass = mass.mass;
  body.originShiftX = mass.shift;
  auto& shape = cache.shapes[{geometryKey, mass.shift}];
  if (!shape && geo.meshShape) shape = geo.meshShape;
  // A canal keeps its s from the profile's x; the shift to the c.g. is its frame's origin.
  if (!shape && geo.canal) shape = makeCanalShape(*geo.canal, Mat3::Identity(), Vec3(mass.shift, 0, 0));
  if (!shape)
    shape = makeChainShape(mass.shift != 0.0 ? shiftedChain(geo.chain, mass.shift) : geo.chain);
  body.shape = shape;
  body.sphereCount = body.shape->model == ElementModel::kSphereChain ? body.shape->chain.size() : 0;
  body.model = geo.type == "sphere" || geo.type == "sphere_chain" ? "chain" : geo.model;
  body.chainDeviation = geo.deviation;
  body.chainSideDeviation = geo.sideDeviation;
  body.canalDeviation = geo.canalDeviation;

  BodyState& s = body.initial;
  s.positionInertial = in.optionalVec3(v, path, "position");
  if (const Json* q = in.find(v, "orientation")) {
    const std::string key = field(path, "orientation");
    const Eigen::Vector4d c = in.vector<4>(*q, key, "a unit quaternion [w, x, y, z]");
    const double norm = c.norm();
    if (!(std::abs(norm - 1.0) <= kUnitQuaternionTolerance))
      in.fail(key, "is not a unit quaternion (|q| = " + formatDouble(norm) + ")");
    s.orientation = Quat(c(0) / norm, c(1) / norm, c(2) / norm, c(3) / norm);
  }
  s.velocityInertial = in.optionalVec3(v, path, "velocity");
  s.omegaBody = in.optionalVec3(v, path, "angular_velocity");
  return body;
}

}  // namespace

InputError::InputError(std::string file, std::string key, std::string body, std::string problem)
    : std::runtime_error([&] {
        std::string m = file;
        if (!key.empty()) m += ": " + key;
        if (!body.empty()) m += " (body " + clip(Json(body).dump()) + ")";
        m += ": " + problem;
        return clip(m, 1000);
      }()),
      file_(std::move(file)),
      key_(std::move(key)),
      body_(std::move(body)),
      problem_(std::move(problem)) {}

namespace {

// The bodies in scene order, each checked as it is read against the others' names; then their
// totals. Finite inputs can still overflow the totals the outputs report (a speed of 1e300 m/s
// has an infinite kinetic energy), which would then be written as null: each body's, and
// their sums, must be finite at t = 0. The totals wait for the scene's gravity, which a file
// may give after its bodies.
class BodyList {
 public:
  BodyList(Reader& in, std::vector<SceneBody>& out) : in_(in), out_(out) {}
  void setTolerance(std::optional<double> tolerance) { tolerance_ = tolerance; }
  void add(const Json& v) {
    const std::size_t i = out_.size();
    const std::string path = element("bodies", i);
    SceneBody body = readBody(in_, v, path, cache_, tolerance_);
    if (const auto [it, inserted] = seen_.emplace(body.name, i); !inserted)
      in_.fail(field(path, "name"),
               "duplicate body name (also bodies[" + std::to_string(it->second) + "])");
    usesTolerance_ |= body.geometryType == "revolution" || body.geometryType == "mesh";
    out_.push_back(std::move(body));
    in_.setBody("");
  }
  // Whether a body read so far is of a kind the scene's tolerance applies to.
  bool usesTolerance() const { return usesTolerance_; }
  // Each body's totals in order, then (`sums`) their sums (bodyTotals: energy, momentum,
  // angular momentum about the origin under `gravity`).
  void checkTotals(const Vec3& gravity, bool sums) const {
    double energy = 0.0;
    Vec3 linearMomentum = Vec3::Zero(), angularMomentum = Vec3::Zero();
    for (std::size_t i = 0; i < out_.size(); ++i) {
      const SceneBody& body = out_[i];
      const BodyState& s = body.initial;
      const SystemTotals share = bodyTotals(s, body.mass, gravity);
      if (!std::isfinite(share.energy) || !share.linearMomentum.allFinite() ||
          !share.angularMomentum.allFinite()) {
        in_.setBody(body.name);
        in_.fail(element("bodies", i),
                 "its energy, momentum or angular momentum is beyond double precision "
                 "(largest velocity component " +
                     formatDouble(s.velocityInertial.cwiseAbs().maxCoeff()) +
                     " m/s, largest position component " +
                     formatDouble(s.positionInertial.cwiseAbs().maxCoeff()) + " m)");
      }
      energy += share.energy;
      linearMomentum += share.linearMomentum;
      angularMomentum += share.angularMomentum;
    }
    if (sums &&
        (!std::isfinite(energy) || !linearMomentum.allFinite() || !angularMomentum.allFinite()))
      in_.fail("bodies",
               "their total energy, momentum or angular momentum is beyond double precision");
  }

 private:
  Reader& in_;
  std::vector<SceneBody>& out_;
  std::optional<double> tolerance_;
  ShapeCache cache_;
  std::unordered_map<std::string, std::size_t> seen_;
  bool usesTolerance_ = false;
};

// Reading the bodies while the parser reads the file (see parseScene): the scene's tolerance
// if it came before "bodies", whether the streamed reading holds, and the first body error.
struct BodyStream {
  std::string key;  // the top-level key being read
  std::optional<Json> toleranceBefore;
  bool inBodies = false, bodiesSeen = false, toleranceSet = false, toleranceAfter = false;
  bool bodiesTwice = false;
  std::size_t elements = 0;
  std::optional<InputError> error;  // the first body's error, raised after the top level's
};

Scene parseSceneText(const std::string& text, const std::filesystem::path& file, bool stream) {
  const std::string fileName = file.string();
  Reader in(fileName);
  Scene scene;
  BodyList list(in, scene.bodies);
  BodyStream st;
  // The first body error stops the reading of bodies; it is raised once the top level has
  // been read, and after the totals of the bodies before it, as a reading in order raises it.
  const auto addBody = [&](const Json& v) {
    try {
      list.add(v);
    } catch (const InputError& e) {
      st.error = e;
      in.setBody("");
    }
  };
  using Event = Json::parse_event_t;
  // Depth 1: the top level's keys and values; depth 2: the elements of its arrays.
  const auto callback = [&](int depth, Event event, Json& parsed) {
    if (depth == 1 && event == Event::key) {
      st.key = parsed.get<std::string>();
      st.bodiesTwice |= st.bodiesSeen && st.key == "bodies";
      st.toleranceAfter |= st.bodiesSeen && st.key == "tolerance";
      return true;
    }
    if (depth == 1 && (event == Event::value || event == Event::array_end ||
                       event == Event::object_end)) {
      if (st.inBodies && event == Event::array_end) st.inBodies = false;
      if (!st.bodiesSeen && st.key == "tolerance") st.toleranceBefore = parsed;
      return true;
    }
    if (depth == 1 && event == Event::array_start && st.key == "bodies") {
      st.bodiesSeen = st.inBodies = true;
      return true;
    }
    if (depth != 2 || !st.inBodies ||
        !(event == Event::value || event == Event::array_end || event == Event::object_end))
      return true;
    ++st.elements;
    if (st.bodiesTwice || st.error) return false;
    if (!st.toleranceSet) {
      // As the top level reads it below, which reports a bad one first.
      try {
        if (st.toleranceBefore) list.setTolerance(in.positive(*st.toleranceBefore, "tolerance"));
      } catch (const InputError& e) {
        st.error = e;
        return false;
      }
      st.toleranceSet = true;
    }
    addBody(parsed);
    return false;  // read: dropped from the document
  };
  Json root;
  try {
    root = stream ? Json::parse(text, callback) : Json::parse(text);
  } catch (const Json::exception& e) {
    throwParseFailure(text, fileName, e.what());
  }
  // Read with the whole document kept: "bodies" twice (the last one counts), or a scene
  // tolerance given after bodies it may apply to.
  if (st.bodiesTwice || (st.toleranceAfter && (list.usesTolerance() || st.error)))
    return parseSceneText(text, file, false);
  if (!root.is_object()) in.fail("", "a scene must be a JSON object, got " + describe(root));

  scene.file = file;
  const Json* name = in.find(root, "name");
  scene.name = name ? in.string(*name, "name") : file.stem().string();
  scene.duration = in.positive(in.require(root, "", "duration"), "duration");
  scene.timeStep = in.positive(in.require(root, "", "time_step"), "time_step");
  if (scene.duration / scene.timeStep > kMaxSteps)
    in.fail("time_step", "duration / time_step is more than 1e10 steps (duration " +
                             formatDouble(scene.duration) + " s, time_step " +
                             formatDouble(scene.timeStep) + " s)");
  scene.gravity = in.optionalVec3(root, "", "gravity");
  if (const Json* cr = in.find(root, "restitution")) {
    scene.restitution = in.number(*cr, "restitution");
    if (!(scene.restitution >= 0.0 && scene.restitution <= 1.0))
      in.fail("restitution", "must be in [0, 1], got " + formatDouble(scene.restitution));
  }
  if (const Json* interval = in.find(root, "output_interval")) {
    scene.outputInterval = in.number(*interval, "output_interval");
    if (scene.outputInterval < 0.0)
      in.fail("output_interval", "must not be negative, got " + formatDouble(scene.outputInterval));
  }

  if (const Json* continuous = in.find(root, "continuous_collision")) {
    if (!continuous->is_boolean())
      in.fail("continuous_collision", "must be true or false, got " + describe(*continuous));
    scene.continuousCollision = continuous->get<bool>();
  }
  if (const Json* tolerance = in.find(root, "tolerance"))
    scene.tolerance = in.positive(*tolerance, "tolerance");

  const Json& bodies = in.array(in.require(root, "", "bodies"), "bodies", "an array of bodies");
  if (bodies.empty() && st.elements == 0)
    in.fail("bodies", "is empty (a scene needs at least one body)");
  list.setTolerance(scene.tolerance);
  for (const Json& body : bodies) {  // those not read while parsing
    if (st.error) break;
    addBody(body);
  }
  // The sums only once every body is read (a body's own error comes before them).
  list.checkTotals(scene.gravity, !st.error);
  if (st.error) throw *st.error;
  return scene;
}

}  // namespace

// The bodies are read one by one as the parser completes each element of the top-level
// "bodies" array, and dropped from the document: a 10^6-body scene's whole document took
// 1.8 GB, and building and freeing it was a third of the 13 s the scene took to read. Of the
// top level, the bodies need only "tolerance" (revolution and mesh bodies' chains; their
// totals, checked after, need "gravity"): a scene that gives it after bodies it may apply to
// (a writer that sorts its keys puts "bodies" first), or "bodies" twice, is read again with
// the whole document kept. Either way the errors are those of reading the top level first and
// then each body in order.
Scene parseScene(const std::string& text, const std::filesystem::path& file) {
  return parseSceneText(text, file, true);
}

Scene readScene(const std::filesystem::path& file) {
  const std::string fileName = file.string();
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw InputError(fileName, "", "", "is a directory, not a scene file");
  std::FILE* f = std::fopen(fileName.c_str(), "rb");
  if (!f) throw InputError(fileName, "", "", std::string("cannot open: ") + std::strerror(errno));
  std::string text;
  // Grown in one step where the size is known (a 10^6-body scene is 240 MB, and growing it by
  // doubling copied it about twice more).
  if (const auto size = std::filesystem::file_size(file, ec); !ec && size <= kMaxSceneBytes)
    text.reserve(static_cast<std::size_t>(size));
  char buffer[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) {
    text.append(buffer, n);
    if (text.size() > kMaxSceneBytes) {
      std::fclose(f);
      throw InputError(fileName, "", "",
                       "is larger than " + std::to_string(kMaxSceneBytes >> 20) +
                           " MiB: not a scene file");
    }
  }
  const bool readFailed = std::ferror(f) != 0;
  const int readErrno = errno;
  std::fclose(f);
  if (readFailed)
    throw InputError(fileName, "", "", std::string("cannot read: ") + std::strerror(readErrno));
  return parseScene(text, file);
}

void registerBodies(const Scene& scene, CollisionService& service) {
  service.reserveBodies(service.bodyCount() + static_cast<int>(scene.bodies.size()));
  for (const SceneBody& b : scene.bodies) service.addBody(b.shape, b.mass);
}

std::vector<BodyState> initialStates(const Scene& scene) {
  std::vector<BodyState> states;
  states.reserve(scene.bodies.size());
  for (const SceneBody& b : scene.bodies) states.push_back(b.initial);
  return states;
}

}  // namespace scatter::io
