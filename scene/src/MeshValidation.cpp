// Topology analysis and the spec §2 checks on M_curv / M_flat.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <optional>
#include <string>
#include <unordered_map>

#include "scene/Mesh.hpp"

namespace thinvol {

namespace {

bool inRange(const Face& f, std::size_t n) {
  return f[0] < n && f[1] < n && f[2] < n;
}
bool degenerate(const Face& f) {
  return f[0] == f[1] || f[1] == f[2] || f[0] == f[2];
}

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void unite(std::size_t a, std::size_t b) { parent_[find(a)] = find(b); }

 private:
  std::vector<std::size_t> parent_;
};

// The first offender of each kind, so that messages can name it.
struct TopologyDetail {
  MeshTopology topology;
  std::optional<std::array<std::uint32_t, 2>> badEdge;
  std::size_t badEdgeUses = 0;
  bool badEdgeSameDirection = false;
  std::optional<std::uint32_t> badVertex, isolatedVertex;
};

// Faces with an index out of range or a repeated index are left out: they
// have no edges or area to speak of, and validation reports them first.
TopologyDetail analyse(std::size_t vertexCount, const std::vector<Face>& faces) {
  TopologyDetail d;
  MeshTopology& t = d.topology;
  t.vertices = vertexCount;
  std::vector<const Face*> valid;
  for (const Face& f : faces)
    if (inRange(f, vertexCount) && !degenerate(f)) valid.push_back(&f);
  t.faces = valid.size();

  // Undirected edges with the number of uses in each direction (lo -> hi, hi -> lo).
  struct Uses {
    std::uint32_t lo, hi;
    std::size_t forward = 0, backward = 0;
  };
  std::vector<Uses> edges;
  std::unordered_map<std::uint64_t, std::size_t> edgeIndex;
  edgeIndex.reserve(valid.size() * 2);
  for (const Face* f : valid)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = (*f)[k], b = (*f)[(k + 1) % 3];
      const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
      auto [it, added] = edgeIndex.try_emplace((std::uint64_t(lo) << 32) | hi, edges.size());
      if (added) edges.push_back({lo, hi});
      (a < b ? edges[it->second].forward : edges[it->second].backward) += 1;
    }
  t.edges = edges.size();

  UnionFind boundary(vertexCount);
  std::vector<char> onBoundary(vertexCount, 0);
  for (const Uses& e : edges) {
    const std::size_t uses = e.forward + e.backward;
    // Two faces using an edge in the same direction are oriented against
    // each other: no consistent normal, as bad for the frames as a fin.
    const bool sameDirection = uses == 2 && (e.forward == 2 || e.backward == 2);
    if (uses > 2 || sameDirection) {
      ++t.nonManifoldEdges;
      if (!d.badEdge) {
        d.badEdge = std::array<std::uint32_t, 2>{e.lo, e.hi};
        d.badEdgeUses = uses;
        d.badEdgeSameDirection = sameDirection;
      }
    }
    if (uses == 1) {
      boundary.unite(e.lo, e.hi);
      onBoundary[e.lo] = onBoundary[e.hi] = 1;
    }
  }
  // Loops that touch at a vertex count once; that vertex is non-manifold.
  for (std::size_t v = 0; v < vertexCount; ++v)
    if (onBoundary[v] && boundary.find(v) == v) ++t.boundaryLoops;

  // Faces around each vertex, compressed rows.
  std::vector<std::size_t> start(vertexCount + 1, 0);
  for (const Face* f : valid)
    for (std::uint32_t v : *f) ++start[v + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<const Face*> around(start.back());
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (const Face* f : valid)
    for (std::uint32_t v : *f) around[fill[v]++] = f;

  // A vertex is manifold when its link (the edge opposite it in each face)
  // is one path or one cycle: connected, no neighbour in more than two faces.
  std::vector<std::uint32_t> neighbours;
  std::vector<int> degree;
  for (std::size_t v = 0; v < vertexCount; ++v) {
    if (start[v] == start[v + 1]) {
      ++t.isolatedVertices;
      if (!d.isolatedVertex) d.isolatedVertex = std::uint32_t(v);
      continue;
    }
    neighbours.clear();
    for (std::size_t i = start[v]; i < start[v + 1]; ++i)
      for (std::uint32_t w : *around[i])
        if (w != v) neighbours.push_back(w);
    std::sort(neighbours.begin(), neighbours.end());
    neighbours.erase(std::unique(neighbours.begin(), neighbours.end()), neighbours.end());
    auto local = [&](std::uint32_t w) {
      return std::size_t(std::lower_bound(neighbours.begin(), neighbours.end(), w) -
                         neighbours.begin());
    };
    degree.assign(neighbours.size(), 0);
    UnionFind link(neighbours.size());
    for (std::size_t i = start[v]; i < start[v + 1]; ++i) {
      const Face& f = *around[i];
      const int k = f[0] == v ? 0 : f[1] == v ? 1 : 2;
      const std::size_t a = local(f[(k + 1) % 3]), b = local(f[(k + 2) % 3]);
      ++degree[a];
      ++degree[b];
      link.unite(a, b);
    }
    bool manifold = *std::max_element(degree.begin(), degree.end()) <= 2;
    for (std::size_t i = 1; i < neighbours.size() && manifold; ++i)
      manifold = link.find(i) == link.find(0);
    if (!manifold) {
      ++t.nonManifoldVertices;
      if (!d.badVertex) d.badVertex = std::uint32_t(v);
    }
  }
  t.eulerCharacteristic = long(t.vertices) - long(t.edges) + long(t.faces);
  return d;
}

bool finite(const glm::dvec3& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

double totalArea(const std::vector<glm::dvec3>& p, const std::vector<Face>& faces) {
  double a = 0.0;
  for (const Face& f : faces)
    a += 0.5 * glm::length(glm::cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]]));
  return a;
}

// Eigen-decomposition of a symmetric 3x3 matrix by cyclic Jacobi rotations
// (exact enough for a covariance, and no dependency for one small solve).
// Returns eigenvalues ascending; column i of `vectors` belongs to value i.
glm::dvec3 symmetricEigen(glm::dmat3 a, glm::dmat3& vectors) {
  glm::dmat3 v(1.0);
  for (int sweep = 0; sweep < 50; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    if (off <= 1e-300) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == 0.0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t =
            (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        glm::dmat3 j(1.0);  // a <- J^T a J zeroes a[p][q]
        j[p][p] = c;
        j[q][q] = c;
        j[q][p] = s;  // glm is column-major: j[col][row]
        j[p][q] = -s;
        a = glm::transpose(j) * a * j;
        v = v * j;
      }
  }
  glm::dvec3 values(a[0][0], a[1][1], a[2][2]);
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int i, int k) { return values[i] < values[k]; });
  vectors = glm::dmat3(v[order[0]], v[order[1]], v[order[2]]);
  return {values[order[0]], values[order[1]], values[order[2]]};
}

std::string faceText(const Face& f) {
  return "(" + std::to_string(f[0]) + ", " + std::to_string(f[1]) + ", " + std::to_string(f[2]) +
         ")";
}

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

// Spec §2: M_flat lies in z = 0 with its faces counter-clockwise from +z.
Result<void> conformFlat(std::vector<glm::dvec3>& flat, const std::vector<Face>& faces,
                         const std::string& flatName, std::vector<std::string>* warnings) {
  glm::dvec3 lo = flat[0], hi = flat[0], centroid(0.0);
  for (const glm::dvec3& p : flat) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
    centroid += p;
  }
  centroid /= double(flat.size());
  const double diameter = glm::length(hi - lo);
  if (!(diameter > 0.0))
    return badInput(flatName, "M_flat is degenerate: all its vertices are at one point");

  glm::dmat3 covariance(0.0);
  for (const glm::dvec3& p : flat) covariance += glm::outerProduct(p - centroid, p - centroid);
  covariance /= double(flat.size());
  glm::dmat3 axes;
  const glm::dvec3 spread = symmetricEigen(covariance, axes);
  if (std::sqrt(std::max(spread[1], 0.0)) <= 1e-9 * diameter)
    return badInput(flatName, "M_flat is degenerate: its vertices are collinear");
  if (totalArea(flat, faces) <= 1e-12 * diameter * diameter)
    return badInput(flatName, "M_flat is degenerate: its total area is zero");

  glm::dvec3 normal = axes[0];
  double worst = 0.0;
  std::size_t worstVertex = 0;
  for (std::size_t i = 0; i < flat.size(); ++i) {
    const double dist = std::abs(glm::dot(flat[i] - centroid, normal));
    if (dist > worst) worst = dist, worstVertex = i;
  }
  const double tolerance = 1e-6 * diameter;
  if (worst > tolerance)
    return badInput(flatName, "M_flat is not planar: vertex " + std::to_string(worstVertex) +
                                  " is " + number(worst) + " from its best-fit plane (tolerance " +
                                  number(tolerance) + ")");

  const bool inXY =
      std::all_of(flat.begin(), flat.end(), [](const glm::dvec3& p) { return p.z == 0.0; });
  if (!inXY) {
    // Take the normal nearer +z, so a plane near xy is not turned over (its
    // winding then decides mirroring below); for a plane containing z, the
    // side the faces wind around, so the rotation leaves them CCW.
    glm::dvec3 areaVector(0.0);
    for (const Face& f : faces)
      areaVector += glm::cross(flat[f[1]] - flat[f[0]], flat[f[2]] - flat[f[0]]);
    const double side = std::abs(normal.z) > 1e-9 ? normal.z : glm::dot(normal, areaVector);
    if (side < 0.0) normal = -normal;
    // Rodrigues: the smallest rotation taking normal to +z, about the origin
    // (coordinates are kept, not re-centred).
    const glm::dvec3 z(0.0, 0.0, 1.0);
    const glm::dvec3 axis = glm::cross(normal, z);
    const double s2 = glm::dot(axis, axis), c = glm::dot(normal, z);
    glm::dmat3 rotation(1.0);
    if (s2 > 1e-30) {
      const glm::dmat3 k(glm::dvec3(0.0, axis.z, -axis.y), glm::dvec3(-axis.z, 0.0, axis.x),
                         glm::dvec3(axis.y, -axis.x, 0.0));
      rotation = glm::dmat3(1.0) + k + k * k * ((1.0 - c) / s2);
    }
    for (glm::dvec3& p : flat) {
      p = rotation * p;
      p.z = 0.0;
    }
    if (warnings)
      warnings->push_back(flatName +
                          ": M_flat is not in the xy-plane; rotated into it by its best-fit plane");
  }

  std::size_t ccw = 0, cw = 0;
  const double tiny = 1e-14 * diameter * diameter;
  for (const Face& f : faces) {
    const glm::dvec3 e1 = flat[f[1]] - flat[f[0]], e2 = flat[f[2]] - flat[f[0]];
    const double twiceArea = e1.x * e2.y - e1.y * e2.x;
    if (twiceArea > tiny) ++ccw;
    if (twiceArea < -tiny) ++cw;
  }
  if (ccw > 0 && cw > 0)
    return badInput(flatName, "M_flat has " + std::to_string(std::min(ccw, cw)) +
                                  " flipped faces (folded parameterisation)");
  if (cw > 0) {
    for (glm::dvec3& p : flat) p.x = -p.x;
    if (warnings)
      warnings->push_back(flatName + ": M_flat faces are clockwise seen from +z; mirrored");
  }
  return {};
}

}  // namespace

MeshTopology analyseTopology(std::size_t vertexCount, const std::vector<Face>& faces) {
  return analyse(vertexCount, faces).topology;
}

Result<void> validateMeshPair(MeshPair& pair, const std::string& curvedName,
                              const std::string& flatName, std::vector<std::string>* warnings) {
  const std::size_t n = pair.curved.size();
  if (pair.flat.size() != n)
    return badInput(flatName, "M_flat has " + std::to_string(pair.flat.size()) +
                                  " vertices, M_curv has " + std::to_string(n) + " (" + curvedName +
                                  ")");
  if (n == 0) return badInput(curvedName, "M_curv has no vertices");
  for (std::size_t i = 0; i < n; ++i) {
    if (!finite(pair.curved[i]))
      return badInput(curvedName, "vertex " + std::to_string(i) + " has a non-finite coordinate");
    if (!finite(pair.flat[i]))
      return badInput(flatName, "vertex " + std::to_string(i) + " has a non-finite coordinate");
  }
  if (pair.faces.empty()) return badInput(curvedName, "the mesh has no faces");
  for (std::size_t f = 0; f < pair.faces.size(); ++f) {
    const Face& face = pair.faces[f];
    for (std::uint32_t v : face)
      if (v >= n)
        return badInput(curvedName, "face " + std::to_string(f) + " refers to vertex " +
                                        std::to_string(v) + ", but the mesh has only " +
                                        std::to_string(n) + " vertices");
    for (int k = 0; k < 3; ++k)
      if (face[k] == face[(k + 1) % 3])
        return badInput(curvedName, "face " + std::to_string(f) + " " + faceText(face) +
                                        " is degenerate: it uses vertex " +
                                        std::to_string(face[k]) + " twice");
  }

  const TopologyDetail d = analyse(n, pair.faces);
  const MeshTopology& t = d.topology;
  if (d.badEdge) {
    const std::string edge =
        "(" + std::to_string((*d.badEdge)[0]) + ", " + std::to_string((*d.badEdge)[1]) + ")";
    if (d.badEdgeSameDirection)
      return badInput(curvedName, "edge " + edge +
                                      " is used twice in the same direction: its two faces are "
                                      "oriented inconsistently");
    return badInput(curvedName, "non-manifold edge " + edge + ": it is used by " +
                                    std::to_string(d.badEdgeUses) + " faces (" +
                                    std::to_string(t.nonManifoldEdges) + " such edges)");
  }
  if (d.badVertex)
    return badInput(curvedName, "non-manifold vertex " + std::to_string(*d.badVertex) +
                                    ": its faces do not form a single fan (" +
                                    std::to_string(t.nonManifoldVertices) + " such vertices)");
  if (d.isolatedVertex)
    return badInput(curvedName, "vertex " + std::to_string(*d.isolatedVertex) +
                                    " is used by no face (" + std::to_string(t.isolatedVertices) +
                                    " unused vertices)");
  if (t.boundaryLoops == 0)
    return badInput(curvedName, "mesh is closed: a disc needs one boundary loop");
  if (t.boundaryLoops > 1)
    return badInput(curvedName, "mesh has " + std::to_string(t.boundaryLoops) +
                                    " boundary loops: a disc needs one (holes are not supported)");
  if (t.eulerCharacteristic != 1)
    return badInput(curvedName, "Euler characteristic is " + std::to_string(t.eulerCharacteristic) +
                                    ": a disc has 1 (the mesh has handles or several pieces)");
  return conformFlat(pair.flat, pair.faces, flatName, warnings);
}

Result<MeshPair> loadMeshPair(const std::filesystem::path& curvedPath,
                              const MeshPairLoadOptions& options,
                              std::vector<std::string>* warnings) {
  if (options.flatFromUV && options.flatPath)
    return badInput("", "give either a flat mesh or --flat-from-uv, not both");
  if (!options.flatFromUV && !options.flatPath)
    return badInput("", "no flat mesh: give one or use --flat-from-uv");
  const std::string curvedName = curvedPath.string();
  Result<RawMesh> curved = readMesh(curvedPath, options.flatFromUV);
  if (!curved.ok()) return curved.error();

  MeshPair pair;
  pair.curved = std::move(curved->positions);
  pair.faces = std::move(curved->faces);
  std::string flatName;
  if (options.flatFromUV) {
    flatName = curvedName + " (texture coordinates)";
    pair.flat.reserve(curved->uv.size());
    for (const glm::dvec2& t : curved->uv) pair.flat.emplace_back(t.x, t.y, 0.0);
    // UVs have no physical size: match M_curv's area (spec §2).
    const double flatArea = totalArea(pair.flat, pair.faces);
    const double curvedArea = totalArea(pair.curved, pair.faces);
    if (flatArea > 0.0 && std::isfinite(curvedArea / flatArea)) {
      const double scale = std::sqrt(curvedArea / flatArea);
      for (glm::dvec3& p : pair.flat) p *= scale;
    }
  } else {
    flatName = options.flatPath->string();
    Result<RawMesh> flat = readMesh(*options.flatPath);
    if (!flat.ok()) return flat.error();
    if (flat->positions.size() != pair.curved.size())
      return badInput(flatName, "M_flat has " + std::to_string(flat->positions.size()) +
                                    " vertices, M_curv has " + std::to_string(pair.curved.size()) +
                                    " (" + curvedName + ")");
    if (flat->faces.size() != pair.faces.size())
      return badInput(flatName, "M_flat has " + std::to_string(flat->faces.size()) +
                                    " faces, M_curv has " + std::to_string(pair.faces.size()) +
                                    " (" + curvedName + ")");
    for (std::size_t f = 0; f < pair.faces.size(); ++f)
      if (flat->faces[f] != pair.faces[f])
        return badInput(flatName, "face " + std::to_string(f) + " differs: M_curv has " +
                                      faceText(pair.faces[f]) + ", M_flat has " +
                                      faceText(flat->faces[f]));
    pair.flat = std::move(flat->positions);
  }
  TV_TRY(validateMeshPair(pair, curvedName, flatName, warnings));
  return pair;
}

}  // namespace thinvol
