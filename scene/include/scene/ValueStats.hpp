// What the thin view samples, summarised: the values along the normals of
// M_curv through the slab [-front, back], for the transfer-function
// defaults of 16-bit and float volumes (the window from the 1st to the
// 99.5th percentile) and for `check`'s histogram summary. Non-finite
// samples are counted apart (missing data, docs/formats.md).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "scene/Mesh.hpp"
#include "scene/Volume.hpp"

namespace thinvol {

struct SampleStats {
  std::uint64_t samples = 0;    // finite samples
  std::uint64_t nonFinite = 0;  // NaN / Inf samples (not in the percentiles)
  double min = 0.0, max = 0.0;
  double p01 = 0.0, p50 = 0.0, p995 = 0.0;  // 1st, 50th and 99.5th percentiles
  bool empty() const { return samples == 0; }
};

// The values of v along each face normal of M_curv at the face's centroid,
// t from -front to +back mm at half the minimum spacing (at least 3
// samples), trilinear; points outside the voxel box are left out. At most
// maxFaces faces, evenly strided.
SampleStats shellSampleStats(const Volume& v, const std::vector<glm::dvec3>& curved,
                             const std::vector<Face>& faces, double front, double back,
                             std::size_t maxFaces = 20000);

// The percentiles of finite values (NaN/Inf counted, left out).
SampleStats sampleStats(std::vector<double> values);

// The default window of a 16-bit or float volume: [p01, p995], widened to a
// non-empty window around p50 when the samples are (nearly) constant.
std::pair<double, double> percentileWindow(const SampleStats& s);

}  // namespace thinvol
