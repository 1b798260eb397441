// Least-squares conformal maps (Lévy, Petitjean, Ray, Maillot 2002): the
// parameterisation whose per-triangle Jacobian is as close to a similarity as
// possible, in the least-squares sense. Linear, so it is also ARAP's start.
#include <cmath>
#include <vector>

#include <Eigen/Sparse>

#include "FlattenInternal.hpp"
#include "scene/Check.hpp"
#include "scene/Flatten.hpp"

namespace thinvol {

namespace {

// The boundary vertices of a disc (edges used by one face).
std::vector<std::uint32_t> boundaryVertices(std::size_t n, const std::vector<Face>& faces) {
  // An edge a -> b is on the boundary when no face has b -> a.
  std::vector<std::vector<std::uint32_t>> out(n);
  for (const Face& f : faces)
    for (int k = 0; k < 3; ++k) out[f[k]].push_back(f[(k + 1) % 3]);
  std::vector<char> onBoundary(n, 0);
  for (std::uint32_t a = 0; a < n; ++a)
    for (std::uint32_t b : out[a]) {
      bool twin = false;
      for (std::uint32_t c : out[b]) twin = twin || c == a;
      if (!twin) onBoundary[a] = onBoundary[b] = 1;
    }
  std::vector<std::uint32_t> result;
  for (std::uint32_t v = 0; v < n; ++v)
    if (onBoundary[v]) result.push_back(v);
  return result;
}

// Two boundary vertices far apart: a double sweep (farthest from the first,
// then farthest from that) finds the diameter's ends or close to them in
// O(B). Far-apart pins keep the system well conditioned; with exactly two
// pins the LSCM minimiser is unique up to a similarity, so which two does
// not change the (normalised) result.
std::pair<std::uint32_t, std::uint32_t> farPins(const std::vector<glm::dvec3>& p,
                                                const std::vector<std::uint32_t>& boundary) {
  CHECK(boundary.size() >= 2);
  auto farthest = [&](std::uint32_t from) {
    std::uint32_t best = boundary[0];
    double bestD = -1.0;
    for (std::uint32_t v : boundary) {
      double d = glm::length(p[v] - p[from]);
      if (d > bestD) bestD = d, best = v;
    }
    return best;
  };
  std::uint32_t a = farthest(boundary[0]);
  std::uint32_t b = farthest(a);
  return {a, b};
}

}  // namespace

std::vector<glm::dvec2> solveLscm(const std::vector<glm::dvec3>& curved,
                                  const std::vector<Face>& faces) {
  const std::size_t n = curved.size();
  std::vector<std::uint32_t> boundary = boundaryVertices(n, faces);
  auto [pinA, pinB] = farPins(curved, boundary);
  CHECK(pinA != pinB);
  const double d = glm::length(curved[pinB] - curved[pinA]);

  // Unknowns: u_i at column 2k, v_i at 2k + 1 for the k-th free vertex.
  std::vector<long> column(n, -1);
  long freeCount = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (i != pinA && i != pinB) column[i] = freeCount++;
  const glm::dvec2 pinned[2] = {glm::dvec2(0.0), glm::dvec2(d, 0.0)};

  // Per triangle, the Cauchy-Riemann residuals of the linear map (x, y) ->
  // (u, v) on its local isometric coordinates, weighted by sqrt(area):
  // E = sum_T A_T [(u_x - v_y)^2 + (u_y + v_x)^2], Lévy et al.'s conformal
  // energy (it vanishes exactly for orientation-preserving similarities).
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(faces.size() * 12);
  std::vector<double> rhs;
  rhs.reserve(faces.size() * 2);
  long row = 0;
  for (const Face& f : faces) {
    flatten::LocalTriangle t = flatten::localTriangle(curved[f[0]], curved[f[1]], curved[f[2]]);
    if (t.area <= 0.0) continue;
    const double s = std::sqrt(t.area);
    double b0 = 0.0, b1 = 0.0;
    for (int j = 0; j < 3; ++j) {
      // Gradient of the hat function of corner j: the opposite edge turned
      // by +90 degrees over twice the area (the interior lies to its left).
      const glm::dvec2 e = t.q[(j + 2) % 3] - t.q[(j + 1) % 3];
      const double gx = -e.y / (2.0 * t.area), gy = e.x / (2.0 * t.area);
      const std::uint32_t v = f[j];
      // Row 0: u_x - v_y; row 1: u_y + v_x.
      const double cu0 = s * gx, cv0 = -s * gy, cu1 = s * gy, cv1 = s * gx;
      if (column[v] >= 0) {
        triplets.emplace_back(row, 2 * column[v], cu0);
        triplets.emplace_back(row, 2 * column[v] + 1, cv0);
        triplets.emplace_back(row + 1, 2 * column[v], cu1);
        triplets.emplace_back(row + 1, 2 * column[v] + 1, cv1);
      } else {
        const glm::dvec2 p = pinned[v == pinA ? 0 : 1];
        b0 -= cu0 * p.x + cv0 * p.y;
        b1 -= cu1 * p.x + cv1 * p.y;
      }
    }
    rhs.push_back(b0);
    rhs.push_back(b1);
    row += 2;
  }
  Eigen::SparseMatrix<double> a(row, 2 * freeCount);
  a.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::VectorXd b = Eigen::Map<Eigen::VectorXd>(rhs.data(), row);
  // Normal equations: A^T A is symmetric positive definite once two vertices
  // of a connected mesh are pinned; a sparse Cholesky solves it directly.
  Eigen::SparseMatrix<double> normal = a.transpose() * a;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(normal);
  CHECK_MSG(solver.info() == Eigen::Success, "LSCM: the normal equations are singular");
  Eigen::VectorXd x = solver.solve(a.transpose() * b);
  CHECK_MSG(solver.info() == Eigen::Success, "LSCM: the solve failed");

  std::vector<glm::dvec2> uv(n);
  for (std::size_t i = 0; i < n; ++i)
    uv[i] = column[i] >= 0 ? glm::dvec2(x[2 * column[i]], x[2 * column[i] + 1])
                           : pinned[i == pinA ? 0 : 1];
  return uv;
}

}  // namespace thinvol
