// Camera views for the GPU frames and the XR app: asymmetric frusta
// (OpenXR's XrFovf), poses given as a quaternion, parallel-axis stereo eyes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "scene/Camera.hpp"

namespace thinvol {
namespace {

TEST(CameraFrustum, SymmetricAnglesAreTheSymmetricCamera) {
  Camera a;
  a.width = 160;
  a.height = 90;
  a.eye = {3, -2, 40};
  a.target = {1, 2, 0};
  a.fovYDegrees = 50.0;
  Camera b = a;
  const double tanY = std::tan(0.5 * glm::radians(a.fovYDegrees));
  const double ax = std::atan(tanY * 160.0 / 90.0), ay = std::atan(tanY);
  b.fov = FovAngles{-ax, ax, ay, -ay};
  for (int j = 0; j < 90; j += 7)
    for (int i = 0; i < 160; i += 9) {
      const Ray ra = a.pixelRay(i, j), rb = b.pixelRay(i, j);
      EXPECT_NEAR(glm::length(ra.direction - rb.direction), 0.0, 1e-12);
    }
  const FrustumTangents f = a.frustum();
  EXPECT_NEAR(f.right, -f.left, 1e-15);
  EXPECT_NEAR(f.up, tanY, 1e-15);
}

// Property: for random asymmetric frusta, poses and pixels, project inverts
// pixelRay, and the frustum's edges are the image's edges.
TEST(CameraFrustum, AsymmetricProjectInvertsPixelRay) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const glm::dquat q = glm::normalize(glm::dquat(u(rng), u(rng), u(rng), u(rng)));
    const FovAngles fov{-0.8 + 0.3 * u(rng), 0.8 + 0.3 * u(rng), 0.7 + 0.3 * u(rng),
                        -0.7 + 0.3 * u(rng)};
    const Camera c = Camera::fromPose({u(rng) * 50, u(rng) * 50, u(rng) * 50}, q, fov, 97, 61);
    const double x = 97.0 * (0.5 + 0.5 * u(rng)), y = 61.0 * (0.5 + 0.5 * u(rng));
    const Ray r = c.rayThrough(x, y);
    const glm::dvec2 p = c.project(r.origin + (1.0 + 30.0 * (u(rng) + 1.0)) * r.direction);
    EXPECT_NEAR(p.x, x, 1e-7);
    EXPECT_NEAR(p.y, y, 1e-7);
    // The left image edge is angleLeft off the view direction, in the x-z plane of the view.
    const Ray edge = c.rayThrough(0.0, 30.5);
    const double tx = glm::dot(edge.direction, c.right()) / glm::dot(edge.direction, c.forward());
    EXPECT_NEAR(tx, std::tan(fov.angleLeft), 1e-9);
    const Ray top = c.rayThrough(48.5, 0.0);
    const double ty = glm::dot(top.direction, c.trueUp()) / glm::dot(top.direction, c.forward());
    EXPECT_NEAR(ty, std::tan(fov.angleUp), 1e-9);
  }
}

// An XrPosef: identity looks along -z with +y up; a quarter turn about +y
// looks along -x.
TEST(CameraFrustum, PoseOrientationIsOpenXrs) {
  const FovAngles fov{-0.5, 0.5, 0.4, -0.4};
  Camera c = Camera::fromPose({1, 2, 3}, glm::dquat(1, 0, 0, 0), fov, 10, 8);
  EXPECT_NEAR(glm::length(c.forward() - glm::dvec3(0, 0, -1)), 0.0, 1e-15);
  EXPECT_NEAR(glm::length(c.trueUp() - glm::dvec3(0, 1, 0)), 0.0, 1e-15);
  EXPECT_NEAR(glm::length(c.right() - glm::dvec3(1, 0, 0)), 0.0, 1e-15);
  const glm::dquat turn = glm::angleAxis(glm::radians(90.0), glm::dvec3(0, 1, 0));
  c = Camera::fromPose({0, 0, 0}, turn, fov, 10, 8);
  EXPECT_NEAR(glm::length(c.forward() - glm::dvec3(-1, 0, 0)), 0.0, 1e-12);
}

// Stereo eyes: moved by the offset along the right vector, target too.
TEST(CameraFrustum, ShiftedEyesHaveParallelAxes) {
  Camera c;
  c.eye = {0, -50, 200};
  c.target = {5, 5, 0};
  c.up = {0, 1, 0};
  const Camera l = c.shifted(-31.5), r = c.shifted(31.5);
  EXPECT_NEAR(glm::length(r.eye - l.eye), 63.0, 1e-9);
  EXPECT_NEAR(glm::length(l.forward() - c.forward()), 0.0, 1e-15);
  EXPECT_NEAR(glm::length(r.forward() - c.forward()), 0.0, 1e-15);
  EXPECT_NEAR(glm::dot(r.eye - l.eye, c.right()), 63.0, 1e-9);
  EXPECT_TRUE(c.shifted(0.0) == c);
  EXPECT_FALSE(l == r);
}

}  // namespace
}  // namespace thinvol
