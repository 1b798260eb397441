// Shared pieces of the session tests: a scratch folder per test, whole-file
// read/write, and a session state with values that only survive a save when
// every bit is kept.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "CliTestUtil.hpp"
#include "InteractionTestUtil.hpp"
#include "interaction/Session.hpp"

namespace thinvol::test {

namespace fs = std::filesystem;

inline void spit(const fs::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << s;
}

// What a float store keeps of p (as curved.ply does). Through a volatile:
// GCC 12.2 -O2 vectorizes dvec3(double(float(p.x)), double(float(p.y)), ...)
// and drops the x/y conversions (wrong code).
inline glm::dvec3 asFloat(const glm::dvec3& p) {
  glm::dvec3 r;
  for (int i = 0; i < 3; ++i) {
    volatile float f = float(p[i]);
    r[i] = double(f);
  }
  return r;
}

// A fresh folder named after the running test, removed when it passes.
using ScratchDir = CliFixture;

// Settings that differ from every default, so a field dropped on the way
// shows up.
inline interaction::SessionSettings unusualSettings() {
  interaction::SessionSettings s;
  s.inputs.demo = "scroll";
  s.render.mode = RenderMode::IsoDistance;
  s.render.tfMin = 101.25;
  s.render.tfMax = 0.1 + 0.2;  // 0.30000000000000004: needs all 17 digits
  s.render.iso = 117.0 / 3.0;
  s.render.stepVoxels = 0.3;
  s.render.opacityScale = 1.7;
  s.render.earlyTerminationAlpha = 0.99;
  s.render.isoRefinement = 7;
  s.render.crop = Box{{-1.5, 2.0, 3.0}, {4.0, 5.0, 6.25}};
  s.render.drawSurface = false;
  // Each the opposite of its default.
  s.render.preintegrated = true;
  s.render.constantThickness = true;
  s.render.emptySpaceSkipping = false;
  s.render.wireframe = true;
  s.overlay = "crossing";
  s.front = 4.25;
  s.back = 2.25;
  s.context = true;
  Camera c;
  c.kind = Camera::Kind::Orthographic;
  c.width = 320;
  c.height = 200;
  c.eye = {1.0 / 3.0, 2, 3};
  c.target = {0, 0.1, 0};
  c.up = {0, 0, 1};
  c.fovYDegrees = 33;
  c.orthoWidth = 12.5;
  c.orthoHeight = 7.8125;
  s.camera = c;
  s.tool.tool = interaction::Tool::Vertex;
  s.tool.sign = -1;
  s.tool.strength = 0.75;
  s.tool.shape.kind = interaction::BrushShape::Kind::Cylinder;
  s.tool.shape.angleDegrees = 4.5;
  s.tool.shape.radius = 1.0 / 7.0;
  return s;
}

// A shell whose front/back are random doubles (no short decimal form) and
// whose first vertices are moved off the input mesh.
inline Shell randomisedShell(int nu, int nv, std::uint32_t seed) {
  Shell shell = bumpyShell(nu, nv);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 5.0);
  for (std::size_t v = 0; v < shell.vertexCount(); ++v) {
    shell.front[v] = u(rng);
    shell.back[v] = u(rng);
  }
  shell.front[0] = 0.0;  // zero is allowed
  for (std::size_t v = 0; v < 10; ++v) shell.mesh.curved[v] += glm::dvec3(0.0, 0.0, 0.01 * u(rng));
  shell.recomputeFrames();
  return shell;
}

}  // namespace thinvol::test
