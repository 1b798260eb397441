// The flattening driver: checks that M_curv is a disc, runs LSCM (and ARAP
// from it), and puts the result into spec §2's conventions for M_flat.
#include "scene/Flatten.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "FlattenInternal.hpp"

namespace thinvol {

Result<void> checkDisc(const std::vector<glm::dvec3>& curved, const std::vector<Face>& faces,
                       const std::string& name) {
  const std::size_t n = curved.size();
  if (n == 0) return badInput(name, "M_curv has no vertices");
  if (faces.empty()) return badInput(name, "the mesh has no faces");
  for (std::size_t i = 0; i < n; ++i) {
    const glm::dvec3& p = curved[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return badInput(name, "vertex " + std::to_string(i) + " has a non-finite coordinate");
  }
  bool someArea = false;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const Face& face = faces[f];
    for (std::uint32_t v : face)
      if (v >= n)
        return badInput(name, "face " + std::to_string(f) + " refers to vertex " +
                                  std::to_string(v) + ", but the mesh has only " +
                                  std::to_string(n) + " vertices");
    if (face[0] == face[1] || face[1] == face[2] || face[0] == face[2])
      return badInput(name, "face " + std::to_string(f) + " is degenerate: it repeats a vertex");
    someArea = someArea ||
               flatten::localTriangle(curved[face[0]], curved[face[1]], curved[face[2]]).area > 0;
  }
  // Flattening needs what spec §2 asks of every mesh pair: an open disc.
  const MeshTopology t = analyseTopology(n, faces);
  const std::string need = ": flattening needs an open disc (one boundary loop, Euler 1)";
  if (t.nonManifoldEdges > 0)
    return badInput(name, std::to_string(t.nonManifoldEdges) + " non-manifold edges" + need);
  if (t.nonManifoldVertices > 0)
    return badInput(name, std::to_string(t.nonManifoldVertices) + " non-manifold vertices" + need);
  if (t.isolatedVertices > 0)
    return badInput(name, std::to_string(t.isolatedVertices) + " vertices are used by no face");
  if (t.boundaryLoops == 0) return badInput(name, "mesh is closed" + need);
  if (t.boundaryLoops > 1)
    return badInput(name, "mesh has " + std::to_string(t.boundaryLoops) + " boundary loops" + need);
  if (t.eulerCharacteristic != 1)
    return badInput(name,
                    "Euler characteristic is " + std::to_string(t.eulerCharacteristic) + need);
  if (!someArea) return badInput(name, "every face of M_curv has zero area");
  return {};
}

namespace {

double meshArea2(const std::vector<glm::dvec2>& uv, const std::vector<Face>& faces) {
  double a = 0.0;
  for (const Face& f : faces) a += 0.5 * flatten::cross2(uv[f[1]] - uv[f[0]], uv[f[2]] - uv[f[0]]);
  return a;
}

double meshArea3(const std::vector<glm::dvec3>& p, const std::vector<Face>& faces) {
  double a = 0.0;
  for (const Face& f : faces)
    a += 0.5 * glm::length(glm::cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]));
  return a;
}

// Convex hull (Andrew's monotone chain), counter-clockwise, no collinear points.
std::vector<glm::dvec2> convexHull(std::vector<glm::dvec2> p) {
  std::sort(p.begin(), p.end(), [](const glm::dvec2& a, const glm::dvec2& b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<glm::dvec2> h(2 * p.size());
  std::size_t k = 0;
  auto turn = [](const glm::dvec2& o, const glm::dvec2& a, const glm::dvec2& b) {
    return flatten::cross2(a - o, b - o);
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && turn(h[k - 2], h[k - 1], p[i]) <= 0.0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && turn(h[k - 2], h[k - 1], p[i]) <= 0.0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

// The in-plane rotation of M_flat, which the solvers leave arbitrary, is
// chosen for the flat view: the smallest-area bounding rectangle (one of its
// sides lies on a hull edge) becomes axis-aligned, so the --fit view wastes
// the fewest pixels and a long sheet lies straight; of its four quarter
// turns, a landscape one (width >= 0.99 height), and of those the one that
// puts vertex 0 nearest the lower-left corner (for a grid-like mesh, the
// (u, v) = (0, 0) corner where its parameterisation starts). Deterministic,
// and a rotation keeps the faces CCW.
void orientInPlane(std::vector<glm::dvec2>& uv) {
  std::vector<glm::dvec2> hull = convexHull(uv);
  if (hull.size() < 3) return;
  double bestArea = std::numeric_limits<double>::infinity(), bestAngle = 0.0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const glm::dvec2 e = hull[(i + 1) % hull.size()] - hull[i];
    const double len = glm::length(e);
    if (!(len > 0.0)) continue;
    const glm::dvec2 a = e / len, b(-a.y, a.x);
    double lo0 = 1e300, hi0 = -1e300, lo1 = 1e300, hi1 = -1e300;
    for (const glm::dvec2& q : hull) {
      lo0 = std::min(lo0, glm::dot(q, a)), hi0 = std::max(hi0, glm::dot(q, a));
      lo1 = std::min(lo1, glm::dot(q, b)), hi1 = std::max(hi1, glm::dot(q, b));
    }
    const double area = (hi0 - lo0) * (hi1 - lo1);
    if (area < bestArea * (1.0 - 1e-12)) bestArea = area, bestAngle = std::atan2(a.y, a.x);
  }
  struct Candidate {
    double angle;
    bool landscape;
    double cornerDistance;
  };
  std::vector<Candidate> candidates;
  for (int quarter = 0; quarter < 4; ++quarter) {
    const double angle = -bestAngle + quarter * 0.5 * std::numbers::pi;
    const double c = std::cos(angle), sn = std::sin(angle);
    glm::dvec2 lo(1e300), hi(-1e300);
    for (const glm::dvec2& q : hull) {
      const glm::dvec2 r(c * q.x - sn * q.y, sn * q.x + c * q.y);
      lo = glm::min(lo, r);
      hi = glm::max(hi, r);
    }
    const glm::dvec2 v0(c * uv[0].x - sn * uv[0].y, sn * uv[0].x + c * uv[0].y);
    candidates.push_back({angle, hi.x - lo.x >= 0.99 * (hi.y - lo.y), glm::length(v0 - lo)});
  }
  const Candidate* best = &candidates[0];
  for (const Candidate& k : candidates)
    if ((k.landscape && !best->landscape) ||
        (k.landscape == best->landscape && k.cornerDistance < best->cornerDistance))
      best = &k;
  const double c = std::cos(best->angle), sn = std::sin(best->angle);
  for (glm::dvec2& q : uv) q = glm::dvec2(c * q.x - sn * q.y, sn * q.x + c * q.y);
}

}  // namespace

Result<FlattenResult> flattenMesh(const std::vector<glm::dvec3>& curved,
                                  const std::vector<Face>& faces, const FlattenOptions& options,
                                  const std::string& name) {
  TV_TRY(checkDisc(curved, faces, name));
  FlattenResult result;
  std::vector<glm::dvec2> uv = solveLscm(curved, faces);
  if (options.method == FlattenMethod::Arap) {
    FlattenOptions o = options;
    o.maxIterations = std::max(0, o.maxIterations);
    uv = solveArap(curved, faces, std::move(uv), o, result);
  }
  for (const glm::dvec2& p : uv)
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      return Error{ErrorCode::Internal, name, "flattening produced a non-finite vertex"};

  // Spec §2: faces CCW from +z. Both solvers keep M_curv's orientation, so
  // the signed area is positive; a mirror in x repairs it should it not be.
  double signedArea = meshArea2(uv, faces);
  if (signedArea < 0.0) {
    for (glm::dvec2& p : uv) p.x = -p.x;
    signedArea = -signedArea;
  }
  // Both solvers leave the rotation in the plane arbitrary (LSCM's pins,
  // ARAP's rotations): see orientInPlane.
  orientInPlane(uv);
  // LSCM fixes only the shape, not the size (its two pins are arbitrary);
  // ARAP's size is near M_curv's but not equal for a doubly curved sheet.
  // Both are scaled to M_curv's total area: the same convention as
  // --flat-from-uv, so that an exported OBJ's UVs give back this mesh.
  const double curvedArea = meshArea3(curved, faces);
  const double scale = signedArea > 0.0 ? std::sqrt(curvedArea / signedArea) : 1.0;
  glm::dvec2 lo(std::numeric_limits<double>::infinity());
  for (const glm::dvec2& p : uv) lo = glm::min(lo, scale * p);
  result.flat.reserve(uv.size());
  for (const glm::dvec2& p : uv) {
    glm::dvec2 q = scale * p - lo;
    result.flat.emplace_back(std::max(0.0, q.x), std::max(0.0, q.y), 0.0);
  }
  if (options.progress) options.progress(1.0);
  return result;
}

}  // namespace thinvol
