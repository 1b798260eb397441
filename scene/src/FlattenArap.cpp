// As-rigid-as-possible parameterisation (Liu, Zhang, Xu, Gotsman, Gortler
// 2008, "A Local/Global Approach to Mesh Parameterization"): alternately fit
// the closest rotation to each triangle's Jacobian (local step) and solve one
// cotangent-Laplacian system for the vertices (global step). Where LSCM only
// keeps angles, ARAP also keeps lengths: a developable sheet comes out as its
// exact unrolling, and a doubly curved one spreads its stretch evenly.
#include <cmath>
#include <vector>

#include <Eigen/Sparse>

#include "FlattenInternal.hpp"
#include "scene/Check.hpp"
#include "scene/Flatten.hpp"

namespace thinvol {

namespace {

struct ArapFace {
  flatten::LocalTriangle t;
  // Weight of edge (k, k+1): the cotangent of the angle opposite it, at k+2
  // (Liu et al. Eq. (3); the energy per triangle is area * |J - L|_F^2, so
  // negative cotangents of obtuse angles still give a non-negative sum).
  double w[3] = {0.0, 0.0, 0.0};
};

// The closest rotation to a 2x2 matrix S (column-major: s[col][row]) in the
// Frobenius sense: maximises tr(R^T S) over SO(2), which is atan2 of the
// skew part over the trace. Unlike an SVD it needs no reflection fix-up:
// it never returns a reflection, as Liu et al.'s local step requires.
glm::dmat2 closestRotation(const glm::dmat2& s) {
  double angle = std::atan2(s[0][1] - s[1][0], s[0][0] + s[1][1]);
  double c = std::cos(angle), sn = std::sin(angle);
  return glm::dmat2(c, sn, -sn, c);
}

}  // namespace

std::vector<glm::dvec2> solveArap(const std::vector<glm::dvec3>& curved,
                                  const std::vector<Face>& faces, std::vector<glm::dvec2> uv,
                                  const FlattenOptions& options, FlattenResult& info) {
  const std::size_t n = curved.size();
  CHECK(uv.size() == n);
  std::vector<ArapFace> af(faces.size());
  double totalArea = 0.0;
  std::uint32_t pin = 0;
  bool havePin = false;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    af[f].t = flatten::localTriangle(curved[faces[f][0]], curved[faces[f][1]], curved[faces[f][2]]);
    if (af[f].t.area <= 0.0) continue;  // degenerate: no angles, left out (spec §2)
    for (int k = 0; k < 3; ++k) af[f].w[k] = flatten::cotangent(af[f].t.q, (k + 2) % 3);
    totalArea += af[f].t.area;
    if (!havePin) pin = faces[f][0], havePin = true;
  }
  CHECK(havePin && totalArea > 0.0);

  // The global step's matrix is the same every iteration: factor it once.
  // One vertex is pinned at its start position to fix the translation (the
  // energy is translation invariant; rotations are set by the local step).
  std::vector<long> column(n, -1);
  long freeCount = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (i != pin) column[i] = freeCount++;
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(faces.size() * 12);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    if (af[f].t.area <= 0.0) continue;
    for (int k = 0; k < 3; ++k) {
      const long ci = column[faces[f][k]], cj = column[faces[f][(k + 1) % 3]];
      const double w = af[f].w[k];
      if (ci >= 0) triplets.emplace_back(ci, ci, w);
      if (cj >= 0) triplets.emplace_back(cj, cj, w);
      if (ci >= 0 && cj >= 0) {
        triplets.emplace_back(ci, cj, -w);
        triplets.emplace_back(cj, ci, -w);
      }
    }
  }
  Eigen::SparseMatrix<double> laplacian(freeCount, freeCount);
  laplacian.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(laplacian);
  CHECK_MSG(solver.info() == Eigen::Success, "ARAP: the cotangent Laplacian is singular");

  std::vector<glm::dmat2> rotation(faces.size(), glm::dmat2(1.0));
  // Local step, then the energy at the current vertices with those rotations.
  auto localStep = [&]() {
    double energy = 0.0;
    for (std::size_t f = 0; f < faces.size(); ++f) {
      if (af[f].t.area <= 0.0) continue;
      glm::dmat2 s(0.0);
      for (int k = 0; k < 3; ++k) {
        const glm::dvec2 du = uv[faces[f][k]] - uv[faces[f][(k + 1) % 3]];
        const glm::dvec2 dq = af[f].t.q[k] - af[f].t.q[(k + 1) % 3];
        s += af[f].w[k] * glm::outerProduct(du, dq);
      }
      rotation[f] = closestRotation(s);
      for (int k = 0; k < 3; ++k) {
        const glm::dvec2 du = uv[faces[f][k]] - uv[faces[f][(k + 1) % 3]];
        const glm::dvec2 dq = af[f].t.q[k] - af[f].t.q[(k + 1) % 3];
        const glm::dvec2 r = du - rotation[f] * dq;
        energy += af[f].w[k] * glm::dot(r, r);
      }
    }
    return energy / totalArea;
  };

  Eigen::VectorXd bx(freeCount), by(freeCount);
  double previous = localStep();
  info.iterations = 0;
  info.converged = false;
  info.energy = previous;
  for (int it = 0; it < options.maxIterations; ++it) {
    // Global step: minimise sum w |(u_i - u_j) - L_t (q_i - q_j)|^2 over u
    // for the fixed rotations: K u = sum of rotated, weighted edge vectors.
    bx.setZero();
    by.setZero();
    for (std::size_t f = 0; f < faces.size(); ++f) {
      if (af[f].t.area <= 0.0) continue;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t i = faces[f][k], j = faces[f][(k + 1) % 3];
        const glm::dvec2 e = af[f].w[k] * (rotation[f] * (af[f].t.q[k] - af[f].t.q[(k + 1) % 3]));
        const double w = af[f].w[k];
        if (column[i] >= 0) {
          bx[column[i]] += e.x;
          by[column[i]] += e.y;
          if (column[j] < 0) bx[column[i]] += w * uv[j].x, by[column[i]] += w * uv[j].y;
        }
        if (column[j] >= 0) {
          bx[column[j]] -= e.x;
          by[column[j]] -= e.y;
          if (column[i] < 0) bx[column[j]] += w * uv[i].x, by[column[j]] += w * uv[i].y;
        }
      }
    }
    Eigen::VectorXd x = solver.solve(bx), y = solver.solve(by);
    CHECK_MSG(solver.info() == Eigen::Success, "ARAP: the global solve failed");
    for (std::size_t i = 0; i < n; ++i)
      if (column[i] >= 0) uv[i] = glm::dvec2(x[column[i]], y[column[i]]);
    const double energy = localStep();
    info.iterations = it + 1;
    info.energy = energy;
    if (options.progress) options.progress(double(it + 1) / options.maxIterations);
    // Each step can only lower the energy; stop once it no longer moves, or
    // once it is at the level of the input's precision (energy / area is
    // twice the mean squared strain: 1e-14 is a strain of ~7e-8, below the
    // float precision of mesh files): an exactly developable sheet's energy
    // then only jitters in its last bits and its relative change never settles.
    if (std::abs(previous - energy) <= options.tolerance * previous || energy < 1e-14) {
      info.converged = true;
      break;
    }
    previous = energy;
  }
  return uv;
}

}  // namespace thinvol
