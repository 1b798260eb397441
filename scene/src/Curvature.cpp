// Principal curvatures (Rusinkiewicz 2004, following the structure of his
// trimesh2 implementation) and the ray-crossing test of paper Sect. 7.
#include "scene/Curvature.hpp"

#include <algorithm>
#include <cmath>

namespace thinvol {

namespace {

// Rotates the basis (u, v) about the axis perpendicular to its normal and
// newNormal so that its normal becomes newNormal (trimesh2's rot_coord_sys):
// the smallest rotation, so tensors compare between nearly coplanar frames.
void rotateFrame(const glm::dvec3& u, const glm::dvec3& v, const glm::dvec3& newNormal,
                 glm::dvec3& ru, glm::dvec3& rv) {
  ru = u;
  rv = v;
  const glm::dvec3 oldNormal = glm::cross(u, v);
  const double ndot = glm::dot(oldNormal, newNormal);
  if (ndot <= -1.0 + 1e-12) {  // opposite normals: a half turn
    ru = -ru;
    rv = -rv;
    return;
  }
  const glm::dvec3 perpOld = newNormal - ndot * oldNormal;
  const glm::dvec3 dperp = (oldNormal + newNormal) / (1.0 + ndot);
  ru -= dperp * glm::dot(ru, perpOld);
  rv -= dperp * glm::dot(rv, perpOld);
}

// A symmetric 2-D tensor [[a, b], [b, c]] in some tangent basis.
struct Tensor2 {
  double a = 0.0, b = 0.0, c = 0.0;
};

// Re-expresses tensor t, given in basis (ou, ov), in basis (nu, nv) after
// rotating the latter into the former's plane (trimesh2's proj_curv).
Tensor2 projectTensor(const glm::dvec3& ou, const glm::dvec3& ov, const Tensor2& t,
                      const glm::dvec3& nu, const glm::dvec3& nv) {
  glm::dvec3 ru, rv;
  rotateFrame(nu, nv, glm::cross(ou, ov), ru, rv);
  const double u1 = glm::dot(ru, ou), v1 = glm::dot(ru, ov);
  const double u2 = glm::dot(rv, ou), v2 = glm::dot(rv, ov);
  Tensor2 r;
  r.a = t.a * u1 * u1 + t.b * (2.0 * u1 * v1) + t.c * v1 * v1;
  r.b = t.a * u1 * u2 + t.b * (u1 * v2 + u2 * v1) + t.c * v1 * v2;
  r.c = t.a * u2 * u2 + t.b * (2.0 * u2 * v2) + t.c * v2 * v2;
  return r;
}

// Mixed Voronoi areas of a triangle's corners (Meyer et al. 2003): the
// Voronoi region inside the triangle, or its halves/quarters when obtuse.
// e[j] is the edge opposite corner j.
void cornerAreas(const glm::dvec3 e[3], double area, double out[3]) {
  const double l2[3] = {glm::dot(e[0], e[0]), glm::dot(e[1], e[1]), glm::dot(e[2], e[2])};
  const double ew[3] = {l2[0] * (l2[1] + l2[2] - l2[0]), l2[1] * (l2[2] + l2[0] - l2[1]),
                        l2[2] * (l2[0] + l2[1] - l2[2])};
  for (int j = 0; j < 3; ++j) {
    if (ew[j] > 0.0) continue;  // obtuse at corner j
    const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
    out[j1] = -0.25 * l2[j2] * area / glm::dot(e[j], e[j2]);
    out[j2] = -0.25 * l2[j1] * area / glm::dot(e[j], e[j1]);
    out[j] = area - out[j1] - out[j2];
    return;
  }
  const double scale = 0.5 * area / (ew[0] + ew[1] + ew[2]);
  for (int j = 0; j < 3; ++j) out[j] = scale * (ew[(j + 1) % 3] + ew[(j + 2) % 3]);
}

// Any unit vector perpendicular to n.
glm::dvec3 perpendicular(const glm::dvec3& n) {
  glm::dvec3 a = std::abs(n.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  return glm::normalize(a - glm::dot(a, n) * n);
}

}  // namespace

std::vector<PrincipalCurvature> principalCurvatures(const std::vector<glm::dvec3>& p,
                                                    const std::vector<Face>& faces,
                                                    const std::vector<glm::dvec3>& normals) {
  const std::size_t n = p.size();
  // A tangent basis per vertex, started from one of its edges.
  std::vector<glm::dvec3> bu(n), bv(n);
  std::vector<char> haveBasis(n, 0);
  for (const Face& f : faces)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t v = f[k];
      if (haveBasis[v]) continue;
      const glm::dvec3& nv = normals[v];
      glm::dvec3 e = p[f[(k + 1) % 3]] - p[v];
      e -= glm::dot(e, nv) * nv;
      const double l = glm::length(e);
      bu[v] = l > 1e-300 ? e / l : perpendicular(nv);
      bv[v] = glm::cross(nv, bu[v]);
      haveBasis[v] = 1;
    }
  for (std::size_t v = 0; v < n; ++v)
    if (!haveBasis[v]) {
      bu[v] = perpendicular(normals[v]);
      bv[v] = glm::cross(normals[v], bu[v]);
    }

  std::vector<Tensor2> sum(n);
  std::vector<double> weight(n, 0.0);
  for (const Face& f : faces) {
    const glm::dvec3 e[3] = {p[f[2]] - p[f[1]], p[f[0]] - p[f[2]], p[f[1]] - p[f[0]]};
    const glm::dvec3 cr = glm::cross(e[0], e[1]);
    const double twice = glm::length(cr);
    const double longest2 =
        std::max({glm::dot(e[0], e[0]), glm::dot(e[1], e[1]), glm::dot(e[2], e[2])});
    if (!(twice > 1e-12 * longest2)) continue;  // degenerate: no plane (spec §2 policy)
    const glm::dvec3 t = glm::normalize(e[0]);
    const glm::dvec3 nf = cr / twice;
    const glm::dvec3 b = glm::cross(nf, t);
    // Least squares for II in (t, b): II (e.t, e.b) = (dn.t, dn.b) for the
    // three edges, dn the difference of the normals at the edge's ends.
    glm::dmat3 w(0.0);
    glm::dvec3 m(0.0);
    for (int j = 0; j < 3; ++j) {
      const double u = glm::dot(e[j], t), v = glm::dot(e[j], b);
      const glm::dvec3 dn = normals[f[(j + 2) % 3]] - normals[f[(j + 1) % 3]];
      const double dnu = glm::dot(dn, t), dnv = glm::dot(dn, b);
      w[0][0] += u * u;
      w[1][0] += u * v;
      w[2][2] += v * v;
      m[0] += dnu * u;
      m[1] += dnu * v + dnv * u;
      m[2] += dnv * v;
    }
    w[1][1] = w[0][0] + w[2][2];
    w[2][1] = w[1][0];
    w[0][1] = w[1][0];
    w[1][2] = w[2][1];
    if (!(std::abs(glm::determinant(w)) > 1e-300)) continue;
    const glm::dvec3 x = glm::inverse(w) * m;
    // Rusinkiewicz's II is positive where normals spread along the edges
    // (convex seen from the normal side); our κ is positive where the sheet
    // bends towards its normal, hence the minus sign.
    const Tensor2 face{-x[0], -x[1], -x[2]};
    double area[3];
    cornerAreas(e, 0.5 * twice, area);
    for (int j = 0; j < 3; ++j) {
      const std::uint32_t v = f[j];
      const Tensor2 r = projectTensor(t, b, face, bu[v], bv[v]);
      sum[v].a += area[j] * r.a;
      sum[v].b += area[j] * r.b;
      sum[v].c += area[j] * r.c;
      weight[v] += area[j];
    }
  }

  std::vector<PrincipalCurvature> out(n);
  for (std::size_t v = 0; v < n; ++v) {
    PrincipalCurvature& k = out[v];
    if (!(weight[v] > 0.0)) {
      k.d1 = bu[v];
      k.d2 = bv[v];
      continue;
    }
    const double a = sum[v].a / weight[v], b = sum[v].b / weight[v], c = sum[v].c / weight[v];
    const double mean = 0.5 * (a + c), radius = std::hypot(0.5 * (a - c), b);
    k.k1 = mean + radius;
    k.k2 = mean - radius;
    const double angle = 0.5 * std::atan2(2.0 * b, a - c);  // direction of k1
    k.d1 = std::cos(angle) * bu[v] + std::sin(angle) * bv[v];
    k.d2 = glm::cross(normals[v], k.d1);
  }
  return out;
}

std::vector<std::uint8_t> rayCrossingVertices(const Shell& shell,
                                              const std::vector<PrincipalCurvature>& curvature) {
  CHECK(curvature.size() == shell.vertexCount());
  std::vector<std::uint8_t> flags(shell.vertexCount(), 0);
  for (std::size_t v = 0; v < flags.size(); ++v)
    flags[v] =
        shell.front[v] > curvature[v].frontFocal() || shell.back[v] > curvature[v].backFocal();
  return flags;
}

std::size_t clampRayCrossing(Shell& shell, const std::vector<PrincipalCurvature>& curvature,
                             double factor) {
  CHECK(curvature.size() == shell.vertexCount());
  std::size_t changed = 0;
  for (std::size_t v = 0; v < shell.vertexCount(); ++v) {
    const double ff = curvature[v].frontFocal(), bf = curvature[v].backFocal();
    bool c = false;
    if (shell.front[v] > ff) shell.front[v] = factor * ff, c = true;
    if (shell.back[v] > bf) shell.back[v] = factor * bf, c = true;
    changed += c;
  }
  return changed;
}

std::vector<glm::vec4> crossingOverlay(const std::vector<std::uint8_t>& flags) {
  std::vector<glm::vec4> overlay(flags.size(), glm::vec4(0.0f));
  for (std::size_t v = 0; v < flags.size(); ++v)
    if (flags[v]) overlay[v] = glm::vec4(0.7f, 0.0f, 0.0f, 0.7f);
  return overlay;
}

}  // namespace thinvol
