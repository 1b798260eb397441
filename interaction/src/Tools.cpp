// The editing tools of spec §4 (paper Sect. 4: the user widens or narrows
// the sampled slab per region and pushes M_curv onto the structure). The
// laws are stated in Tools.hpp; every application returns its ChangeSet so
// that a stroke can be undone and the renderer can upload only what moved.
#include "interaction/Tools.hpp"

#include <algorithm>
#include <cmath>

#include "scene/Check.hpp"

namespace thinvol::interaction {

std::string_view toString(Tool t) {
  switch (t) {
    case Tool::Front:
      return "front";
    case Tool::Back:
      return "back";
    case Tool::Both:
      return "both";
    case Tool::Vertex:
      return "vertex";
    case Tool::Smooth:
      return "smooth";
    case Tool::Offset:
      return "offset";
  }
  return "?";
}

std::optional<Tool> parseTool(std::string_view s) {
  for (Tool t : {Tool::Front, Tool::Back, Tool::Both, Tool::Vertex, Tool::Smooth, Tool::Offset})
    if (s == toString(t)) return t;
  return std::nullopt;
}

namespace {

VertexChange unchanged(const Shell& shell, std::uint32_t v) {
  VertexChange c;
  c.vertex = v;
  c.frontBefore = c.frontAfter = shell.front[v];
  c.backBefore = c.backAfter = shell.back[v];
  c.curvedBefore = c.curvedAfter = shell.mesh.curved[v];
  c.offsetBefore = c.offsetAfter = shell.offset.empty() ? 0.0 : shell.offset[v];
  return c;
}

bool changed(const VertexChange& c) {
  return c.frontAfter != c.frontBefore || c.backAfter != c.backBefore ||
         c.curvedAfter != c.curvedBefore || c.offsetAfter != c.offsetBefore;
}

// The input sorted by vertex (a ChangeSet's order), validated.
std::vector<VertexWeight> sortedWeights(const Shell& shell,
                                        const std::vector<VertexWeight>& weights) {
  std::vector<VertexWeight> w(weights);
  if (!std::is_sorted(w.begin(), w.end(), [](const VertexWeight& a, const VertexWeight& b) {
        return a.vertex < b.vertex;
      }))
    std::sort(w.begin(), w.end(),
              [](const VertexWeight& a, const VertexWeight& b) { return a.vertex < b.vertex; });
  for (std::size_t i = 0; i < w.size(); ++i) {
    CHECK_MSG(w[i].vertex < shell.vertexCount(), "brush weight for a vertex out of range");
    CHECK_MSG(i == 0 || w[i - 1].vertex < w[i].vertex, "vertex listed twice in brush weights");
    CHECK(std::isfinite(w[i].weight));
  }
  return w;
}

double ringMean(const Shell& shell, const std::vector<double>& values, std::uint32_t v, bool& ok) {
  const auto& adj = shell.adjacency;
  ok = adj.ringSize(v) > 0;
  if (!ok) return 0.0;
  double sum = 0.0;
  for (auto it = adj.ringBegin(v); it != adj.ringEnd(v); ++it) sum += values[*it];
  return sum / double(adj.ringSize(v));
}

}  // namespace

ChangeSet applyTool(Shell& shell, const std::vector<VertexWeight>& weights,
                    const ToolSettings& settings, double dt, double pressure) {
  CHECK_MSG(settings.sign == 1 || settings.sign == -1, "tool sign must be +1 or -1");
  CHECK(std::isfinite(settings.strength));
  CHECK(std::isfinite(dt) && dt >= 0.0);
  CHECK(std::isfinite(pressure));
  CHECK(shell.front.size() == shell.vertexCount() && shell.back.size() == shell.vertexCount());
  // Spec §4: the strength is scaled by trigger pressure in XR.
  const double s = settings.strength * std::clamp(pressure, 0.0, 1.0);
  const std::vector<VertexWeight> w = sortedWeights(shell, weights);

  ChangeSet cs;
  cs.changes.reserve(w.size());
  switch (settings.tool) {
    case Tool::Front:
    case Tool::Back:
    case Tool::Both: {
      const bool doFront = settings.tool != Tool::Back, doBack = settings.tool != Tool::Front;
      for (const VertexWeight& vw : w) {
        VertexChange c = unchanged(shell, vw.vertex);
        double delta = settings.sign * s * vw.weight * dt;
        // Spec §2: front and back are lengths, never negative.
        if (doFront) c.frontAfter = std::max(0.0, c.frontBefore + delta);
        if (doBack) c.backAfter = std::max(0.0, c.backBefore + delta);
        if (changed(c)) cs.changes.push_back(c);
      }
      break;
    }
    case Tool::Smooth: {
      // Means from the values before this application (order-independent).
      for (const VertexWeight& vw : w) {
        bool ok = false;
        double mf = ringMean(shell, shell.front, vw.vertex, ok);
        double mb = ringMean(shell, shell.back, vw.vertex, ok);
        if (!ok) continue;  // an isolated vertex has no neighbourhood to relax to
        VertexChange c = unchanged(shell, vw.vertex);
        double lambda = std::clamp(s * vw.weight * dt, 0.0, 1.0);
        c.frontAfter = std::max(0.0, c.frontBefore + lambda * (mf - c.frontBefore));
        c.backAfter = std::max(0.0, c.backBefore + lambda * (mb - c.backBefore));
        if (changed(c)) cs.changes.push_back(c);
      }
      break;
    }
    case Tool::Offset: {
      CHECK(shell.offset.size() == shell.vertexCount());
      for (const VertexWeight& vw : w) {
        VertexChange c = unchanged(shell, vw.vertex);
        c.offsetAfter = c.offsetBefore + settings.sign * s * vw.weight * dt;  // signed
        if (changed(c)) cs.changes.push_back(c);
      }
      break;
    }
    case Tool::Vertex: {
      CHECK(shell.normals.size() == shell.vertexCount());
      for (const VertexWeight& vw : w) {
        VertexChange c = unchanged(shell, vw.vertex);
        double delta = settings.sign * s * vw.weight * dt;
        c.curvedAfter = c.curvedBefore + delta * shell.normals[vw.vertex];
        if (changed(c)) cs.changes.push_back(c);
      }
      break;
    }
  }
  applyChangeSet(shell, cs, true);
  if (settings.tool == Tool::Vertex) cs.movedVertices = !cs.changes.empty();
  return cs;
}

ChangeSet mapOffsets(Shell& shell, const std::function<double(double)>& f) {
  if (shell.offset.size() != shell.vertexCount()) shell.offset.assign(shell.vertexCount(), 0.0);
  ChangeSet cs;
  for (std::uint32_t v = 0; v < shell.vertexCount(); ++v) {
    VertexChange c = unchanged(shell, v);
    c.offsetAfter = f(c.offsetBefore);
    if (!changed(c)) continue;
    shell.offset[v] = c.offsetAfter;
    cs.changes.push_back(c);
  }
  return cs;
}

void applyChangeSet(Shell& shell, const ChangeSet& cs, bool forward) {
  CHECK(shell.front.size() == shell.vertexCount() && shell.back.size() == shell.vertexCount());
  std::vector<std::uint32_t> moved;
  std::vector<glm::dvec3> previous;
  // Positions are compared rather than trusting movedVertices: applyTool
  // applies a vertex change set before setting the flag, and a length tool's
  // positions equal before and after, so only real moves reach the frames.
  for (const VertexChange& c : cs.changes) {
    CHECK(c.vertex < shell.vertexCount());
    shell.front[c.vertex] = forward ? c.frontAfter : c.frontBefore;
    shell.back[c.vertex] = forward ? c.backAfter : c.backBefore;
    if (!shell.offset.empty()) shell.offset[c.vertex] = forward ? c.offsetAfter : c.offsetBefore;
    const glm::dvec3& target = forward ? c.curvedAfter : c.curvedBefore;
    if (shell.mesh.curved[c.vertex] != target) {
      moved.push_back(c.vertex);
      previous.push_back(shell.mesh.curved[c.vertex]);
      shell.mesh.curved[c.vertex] = target;
    }
  }
  if (!moved.empty()) updateFramesAround(shell, moved, previous);
}

}  // namespace thinvol::interaction
