// Adapted coordinate frames (paper Sect. 3.2, Eqs. (1)-(6)) and the ray
// transform (Eq. (7)), with the robustness policy of spec §2. All in double.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Mesh.hpp"

namespace thinvol {

// Each fallback of spec §2's robustness policy, counted when taken.
enum class Fallback : int {
  ZeroAreaFace,         // a face of M_curv with (near) zero area: skipped in normals
  IsolatedNormal,       // every incident face degenerate: normal taken from a neighbour
  CollinearRing,        // frame operator S near-singular: largest incident face's tangent map
  TangentAlongNormal,   // x̂ nearly parallel to n: x = ŷ × n
  FoldNormal,           // interpolated normal near zero at a fold: the curved face normal
  InterpolatedTangent,  // interpolated x near n after interpolation: rebuilt from y / an axis
  Count
};
inline constexpr int kFallbackCount = int(Fallback::Count);
std::string_view toString(Fallback f);  // e.g. "zero_area_face"

struct FallbackCounts {
  std::array<std::uint64_t, kFallbackCount> n{};
  void add(Fallback f, std::uint64_t k = 1) { n[std::size_t(f)] += k; }
  std::uint64_t operator[](Fallback f) const { return n[std::size_t(f)]; }
  std::uint64_t total() const;
  FallbackCounts& operator+=(const FallbackCounts& o);
};

// An orthonormal, right-handed basis C = {x, y, n} (columns of the matrix).
struct Frame {
  glm::dvec3 x{1, 0, 0}, y{0, 1, 0}, n{0, 0, 1};
  glm::dmat3 matrix() const { return glm::dmat3(x, y, n); }
};

// Vertex 1-rings and incident faces from a face list (compressed rows).
class Adjacency {
 public:
  Adjacency() = default;
  Adjacency(std::size_t vertexCount, const std::vector<Face>& faces);

  std::size_t vertexCount() const { return ringOffset_.empty() ? 0 : ringOffset_.size() - 1; }
  // Distinct neighbours of v (the 1-ring), in no particular order.
  const std::uint32_t* ringBegin(std::uint32_t v) const { return ring_.data() + ringOffset_[v]; }
  const std::uint32_t* ringEnd(std::uint32_t v) const { return ring_.data() + ringOffset_[v + 1]; }
  std::size_t ringSize(std::uint32_t v) const { return ringOffset_[v + 1] - ringOffset_[v]; }
  // Faces incident to v.
  const std::uint32_t* facesBegin(std::uint32_t v) const { return vf_.data() + vfOffset_[v]; }
  const std::uint32_t* facesEnd(std::uint32_t v) const { return vf_.data() + vfOffset_[v + 1]; }

 private:
  std::vector<std::uint32_t> ringOffset_, ring_, vfOffset_, vf_;
};

// Relative thresholds of the robustness policy.
struct FrameTolerances {
  double degenerateArea = 1e-12;  // face area / (longest edge)^2 below this: zero area
  double singularFrame = 1e-8;    // det(S) / (trace(S)/2)^2 below this: collinear ring
  double parallelTangent = 1e-6;  // |x'| / |x̂| below this: x̂ parallel to n
  double zeroNormal = 1e-3;       // |interpolated n| below this: fold fallback
  // |angle-weighted normal sum| / (sum of the angles) below this: the
  // incident normals cancel (a vertex on a 180-degree fold), no direction.
  double cancelledNormal = 1e-9;
};

// Angle-weighted vertex normals (Thürmer & Wüthrich 1998) of M_curv.
std::vector<glm::dvec3> vertexNormals(const std::vector<glm::dvec3>& curved,
                                      const std::vector<Face>& faces, const Adjacency& adjacency,
                                      FallbackCounts& counts, const FrameTolerances& tol = {});
// The normal of one vertex (for incremental updates).
glm::dvec3 vertexNormal(std::uint32_t v, const std::vector<glm::dvec3>& curved,
                        const std::vector<Face>& faces, const Adjacency& adjacency,
                        FallbackCounts& counts, const FrameTolerances& tol = {});

// Eqs. (1)-(6) for one vertex: the frame C_v given its normal n.
Frame vertexFrame(std::uint32_t v, const MeshPair& mesh, const Adjacency& adjacency,
                  const glm::dvec3& normal, FallbackCounts& counts,
                  const FrameTolerances& tol = {});
std::vector<Frame> vertexFrames(const MeshPair& mesh, const Adjacency& adjacency,
                                const std::vector<glm::dvec3>& normals, FallbackCounts& counts,
                                const FrameTolerances& tol = {});

// The zero-area test of the robustness policy: area / (longest edge)^2 below
// tol.degenerateArea. vertexNormals counts Fallback::ZeroAreaFace once per
// such face; incremental updates use the same test to keep the counts.
bool faceDegenerate(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                    const FrameTolerances& tol = {});

// Unit normal of a curved face (zero vector for a degenerate face).
glm::dvec3 faceNormal(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c);

// C_p: barycentric interpolation of three vertex frames, re-orthonormalised
// (n first, then x, y = n × x). faceNormalCurved is the fallback for n.
Frame interpolateFrame(const Frame& a, const Frame& b, const Frame& c, const glm::dvec3& bary,
                       const glm::dvec3& faceNormalCurved, FallbackCounts* counts,
                       const FrameTolerances& tol = {});

// Eq. (7): M_flat's basis is the world basis, so C_p̄^{-1} r = r and the
// transformed ray is r = C_p r̄.
inline glm::dvec3 transformRay(const Frame& cp, const glm::dvec3& rbar) {
  return cp.x * rbar.x + cp.y * rbar.y + cp.n * rbar.z;
}

}  // namespace thinvol
