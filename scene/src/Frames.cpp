// Vertex normals, adapted frames (paper Sect. 3.2) and their interpolation,
// with the robustness policy of spec §2.
#include "scene/Frames.hpp"

#include <algorithm>
#include <cmath>

#include "scene/Check.hpp"

namespace thinvol {

std::string_view toString(Fallback f) {
  switch (f) {
    case Fallback::ZeroAreaFace:
      return "zero_area_face";
    case Fallback::IsolatedNormal:
      return "isolated_normal";
    case Fallback::CollinearRing:
      return "collinear_ring";
    case Fallback::TangentAlongNormal:
      return "tangent_along_normal";
    case Fallback::FoldNormal:
      return "fold_normal";
    case Fallback::InterpolatedTangent:
      return "interpolated_tangent";
    case Fallback::Count:
      break;
  }
  return "?";
}

std::uint64_t FallbackCounts::total() const {
  std::uint64_t t = 0;
  for (auto v : n) t += v;
  return t;
}

FallbackCounts& FallbackCounts::operator+=(const FallbackCounts& o) {
  for (int i = 0; i < kFallbackCount; ++i) n[i] += o.n[i];
  return *this;
}

Adjacency::Adjacency(std::size_t vertexCount, const std::vector<Face>& faces) {
  // Incident faces (CSR).
  vfOffset_.assign(vertexCount + 1, 0);
  for (const Face& f : faces)
    for (auto v : f) {
      CHECK(v < vertexCount);
      ++vfOffset_[v + 1];
    }
  for (std::size_t i = 0; i < vertexCount; ++i) vfOffset_[i + 1] += vfOffset_[i];
  vf_.resize(vfOffset_.back());
  std::vector<std::uint32_t> fill(vfOffset_.begin(), vfOffset_.end() - 1);
  for (std::uint32_t fi = 0; fi < faces.size(); ++fi)
    for (auto v : faces[fi]) vf_[fill[v]++] = fi;
  // 1-rings: the distinct other vertices of the incident faces.
  ringOffset_.assign(vertexCount + 1, 0);
  std::vector<std::uint32_t> tmp;
  std::vector<std::vector<std::uint32_t>> rings(vertexCount);
  for (std::uint32_t v = 0; v < vertexCount; ++v) {
    tmp.clear();
    for (auto it = facesBegin(v); it != facesEnd(v); ++it)
      for (auto w : faces[*it])
        if (w != v) tmp.push_back(w);
    std::sort(tmp.begin(), tmp.end());
    tmp.erase(std::unique(tmp.begin(), tmp.end()), tmp.end());
    rings[v] = tmp;
    ringOffset_[v + 1] = ringOffset_[v] + std::uint32_t(tmp.size());
  }
  ring_.reserve(ringOffset_.back());
  for (auto& r : rings) ring_.insert(ring_.end(), r.begin(), r.end());
}

glm::dvec3 faceNormal(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  glm::dvec3 n = glm::cross(b - a, c - a);
  double len = glm::length(n);
  return len > 0.0 ? n / len : glm::dvec3(0.0);
}

bool faceDegenerate(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                    const FrameTolerances& tol) {
  double longest =
      std::max({glm::dot(b - a, b - a), glm::dot(c - b, c - b), glm::dot(a - c, a - c)});
  double area2 = glm::length(glm::cross(b - a, c - a));
  return !(longest > 0.0) || area2 <= tol.degenerateArea * longest;
}

namespace {

// Interior angle at corner p of triangle (p, q, r), robust for small angles.
double cornerAngle(const glm::dvec3& p, const glm::dvec3& q, const glm::dvec3& r) {
  glm::dvec3 u = q - p, v = r - p;
  return std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v));
}

// Unnormalised angle-weighted sum of the non-degenerate incident face
// normals, and the sum of the weights (the length the sum would have if
// they all agreed).
glm::dvec3 angleWeightedSum(std::uint32_t v, const std::vector<glm::dvec3>& pos,
                            const std::vector<Face>& faces, const Adjacency& adj,
                            const FrameTolerances& tol, double& weight) {
  glm::dvec3 sum(0.0);
  weight = 0.0;
  for (auto it = adj.facesBegin(v); it != adj.facesEnd(v); ++it) {
    const Face& f = faces[*it];
    const glm::dvec3 &a = pos[f[0]], &b = pos[f[1]], &c = pos[f[2]];
    if (faceDegenerate(a, b, c, tol)) continue;  // zero-area faces carry no direction
    int corner = f[0] == v ? 0 : (f[1] == v ? 1 : 2);
    const glm::dvec3& p = pos[f[corner]];
    const glm::dvec3& q = pos[f[(corner + 1) % 3]];
    const glm::dvec3& r = pos[f[(corner + 2) % 3]];
    const double w = cornerAngle(p, q, r);
    sum += w * faceNormal(a, b, c);
    weight += w;
  }
  return sum;
}

// The normalised sum, or false when the normals cancel: a length below
// tol.cancelledNormal of the weights' sum is rounding noise, not a direction.
bool unitSum(const glm::dvec3& sum, double weight, const FrameTolerances& tol, glm::dvec3& n) {
  const double len = glm::length(sum);
  if (!(std::isfinite(len) && weight > 0.0 && len > tol.cancelledNormal * weight)) return false;
  n = sum / len;
  return true;
}

glm::dvec3 anyPerpendicular(const glm::dvec3& n) {
  glm::dvec3 axis = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  return glm::normalize(axis - glm::dot(axis, n) * n);
}

}  // namespace

glm::dvec3 vertexNormal(std::uint32_t v, const std::vector<glm::dvec3>& curved,
                        const std::vector<Face>& faces, const Adjacency& adj,
                        FallbackCounts& counts, const FrameTolerances& tol) {
  double weight = 0.0;
  glm::dvec3 n;
  const glm::dvec3 sum = angleWeightedSum(v, curved, faces, adj, tol, weight);
  if (unitSum(sum, weight, tol, n)) return n;
  // Every incident face degenerate (or their normals cancel): borrow the
  // neighbours' directions.
  counts.add(Fallback::IsolatedNormal);
  glm::dvec3 nb(0.0);
  double count = 0.0;
  for (auto it = adj.ringBegin(v); it != adj.ringEnd(v); ++it) {
    const glm::dvec3 s = angleWeightedSum(*it, curved, faces, adj, tol, weight);
    if (unitSum(s, weight, tol, n)) {
      nb += n;
      count += 1.0;
    }
  }
  return unitSum(nb, count, tol, n) ? n : glm::dvec3(0, 0, 1);
}

std::vector<glm::dvec3> vertexNormals(const std::vector<glm::dvec3>& curved,
                                      const std::vector<Face>& faces, const Adjacency& adj,
                                      FallbackCounts& counts, const FrameTolerances& tol) {
  for (const Face& f : faces)
    if (faceDegenerate(curved[f[0]], curved[f[1]], curved[f[2]], tol))
      counts.add(Fallback::ZeroAreaFace);
  std::vector<glm::dvec3> normals(curved.size());
  for (std::uint32_t v = 0; v < curved.size(); ++v)
    normals[v] = vertexNormal(v, curved, faces, adj, counts, tol);
  return normals;
}

namespace {

// The tangent map of one face, flat -> curved (a 3x2 Jacobian with columns
// J x̄ and J ȳ), used when the 1-ring frame operator is singular.
bool largestFaceTangentMap(std::uint32_t v, const MeshPair& mesh, const Adjacency& adj,
                           glm::dvec3& jx, glm::dvec3& jy) {
  double bestArea = 0.0;
  bool found = false;
  for (auto it = adj.facesBegin(v); it != adj.facesEnd(v); ++it) {
    const Face& f = mesh.faces[*it];
    glm::dvec2 a(mesh.flat[f[0]]), b(mesh.flat[f[1]]), c(mesh.flat[f[2]]);
    glm::dvec2 u = b - a, w = c - a;
    double det = u.x * w.y - u.y * w.x;
    if (std::abs(det) <= bestArea) continue;
    glm::dvec3 eu = mesh.curved[f[1]] - mesh.curved[f[0]];
    glm::dvec3 ew = mesh.curved[f[2]] - mesh.curved[f[0]];
    // [eu ew] = J [u w]  =>  J = [eu ew] [u w]^{-1}
    double inv00 = w.y / det, inv01 = -w.x / det, inv10 = -u.y / det, inv11 = u.x / det;
    jx = eu * inv00 + ew * inv10;
    jy = eu * inv01 + ew * inv11;
    bestArea = std::abs(det);
    found = true;
  }
  return found;
}

}  // namespace

Frame vertexFrame(std::uint32_t v, const MeshPair& mesh, const Adjacency& adj, const glm::dvec3& n,
                  FallbackCounts& counts, const FrameTolerances& tol) {
  // Eq. (3): analysis operator rows ē_k = v̄_k - v̄ (2-D, M_flat lies in z = 0);
  // Eq. (2): S = Tᵀ T, a 2x2 matrix.
  const glm::dvec2 vbar(mesh.flat[v]);
  double s00 = 0, s01 = 0, s11 = 0;
  for (auto it = adj.ringBegin(v); it != adj.ringEnd(v); ++it) {
    glm::dvec2 e = glm::dvec2(mesh.flat[*it]) - vbar;
    s00 += e.x * e.x;
    s01 += e.x * e.y;
    s11 += e.y * e.y;
  }
  double det = s00 * s11 - s01 * s01, halfTrace = 0.5 * (s00 + s11);
  glm::dvec3 xhat(0.0), yhat(0.0);
  bool singular =
      adj.ringSize(v) < 2 || !(halfTrace > 0.0) || det <= tol.singularFrame * halfTrace * halfTrace;
  if (!singular) {
    // Eq. (1): dual frame ẽ_k = S⁻¹ ē_k; Eq. (4): c_k(x̄) = <x̄, ẽ_k>, x̄ = (1,0),
    // ȳ = (0,1); Eq. (5): expand with the curved frame e_k = v_k - v.
    double i00 = s11 / det, i01 = -s01 / det, i11 = s00 / det;
    for (auto it = adj.ringBegin(v); it != adj.ringEnd(v); ++it) {
      glm::dvec2 e = glm::dvec2(mesh.flat[*it]) - vbar;
      glm::dvec2 dual(i00 * e.x + i01 * e.y, i01 * e.x + i11 * e.y);
      glm::dvec3 ek = mesh.curved[*it] - mesh.curved[v];
      xhat += dual.x * ek;
      yhat += dual.y * ek;
    }
  } else {
    counts.add(Fallback::CollinearRing);
    if (!largestFaceTangentMap(v, mesh, adj, xhat, yhat)) {
      xhat = anyPerpendicular(n);
      yhat = glm::cross(n, xhat);
    }
  }
  // Eq. (5): project into the tangent plane; Eq. (6): normalise, y = n × x.
  Frame f;
  f.n = n;
  glm::dvec3 xp = xhat - glm::dot(xhat, n) * n;
  double lx = glm::length(xp), lhat = glm::length(xhat);
  if (lx > tol.parallelTangent * lhat && lx > 0.0) {
    f.x = xp / lx;
  } else {
    // x̂ (nearly) along n: build the basis from ŷ instead, x = ŷ × n.
    counts.add(Fallback::TangentAlongNormal);
    glm::dvec3 yp = yhat - glm::dot(yhat, n) * n;
    double ly = glm::length(yp);
    f.x = ly > 0.0 ? glm::normalize(glm::cross(yp / ly, n)) : anyPerpendicular(n);
  }
  f.y = glm::cross(f.n, f.x);
  return f;
}

std::vector<Frame> vertexFrames(const MeshPair& mesh, const Adjacency& adj,
                                const std::vector<glm::dvec3>& normals, FallbackCounts& counts,
                                const FrameTolerances& tol) {
  std::vector<Frame> frames(mesh.curved.size());
  for (std::uint32_t v = 0; v < frames.size(); ++v)
    frames[v] = vertexFrame(v, mesh, adj, normals[v], counts, tol);
  return frames;
}

Frame interpolateFrame(const Frame& a, const Frame& b, const Frame& c, const glm::dvec3& w,
                       const glm::dvec3& faceNormalCurved, FallbackCounts* counts,
                       const FrameTolerances& tol) {
  Frame f;
  glm::dvec3 n = w.x * a.n + w.y * b.n + w.z * c.n;
  double ln = glm::length(n);
  if (ln > tol.zeroNormal) {
    f.n = n / ln;
  } else {
    // Normals of a sharp fold cancel: the curved triangle's own normal is the
    // only direction left that means anything here.
    if (counts) counts->add(Fallback::FoldNormal);
    double lf = glm::length(faceNormalCurved);
    f.n = lf > 0.0 ? faceNormalCurved / lf : a.n;
  }
  glm::dvec3 x = w.x * a.x + w.y * b.x + w.z * c.x;
  glm::dvec3 xp = x - glm::dot(x, f.n) * f.n;
  double lx = glm::length(xp);
  if (lx > tol.parallelTangent) {
    f.x = xp / lx;
  } else {
    if (counts) counts->add(Fallback::InterpolatedTangent);
    glm::dvec3 y = w.x * a.y + w.y * b.y + w.z * c.y;
    glm::dvec3 yp = y - glm::dot(y, f.n) * f.n;
    double ly = glm::length(yp);
    f.x =
        ly > tol.parallelTangent ? glm::normalize(glm::cross(yp / ly, f.n)) : anyPerpendicular(f.n);
  }
  f.y = glm::cross(f.n, f.x);
  return f;
}

}  // namespace thinvol
