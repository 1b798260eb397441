// The XR app's pure parts: eye cameras for asymmetric frusta, the panel
// placement of spec §5, the bindings file.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "XrBindings.hpp"
#include "XrBrushFeedback.hpp"
#include "XrEyeCamera.hpp"
#include "XrRoomLayers.hpp"
#include "XrInput.hpp"
#include "XrTablet.hpp"
#include "XrTabletControl.hpp"
#include "scene/Phantoms.hpp"

namespace thinvol::app {

namespace {

// Every eye pixel's ray equals the ray of the runtime's asymmetric frustum
// through that pixel, mapped into M_flat's frame.
TEST(XrEyeCamera, EyeCameraIsTheRuntimesAsymmetricFrustum) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int iter = 0; iter < 200; ++iter) {
    EyeFov fov{-0.9 + 0.4 * u(rng), 0.9 + 0.4 * u(rng), 0.8 + 0.3 * u(rng), -0.8 + 0.3 * u(rng)};
    int W = 17 + int(40 * (u(rng) + 1)), H = 13 + int(40 * (u(rng) + 1));
    EyePose pose;
    pose.position = {0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)};
    pose.orientation = glm::normalize(glm::dquat(1.0, 0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng)));
    const glm::dmat4 T_local_flat =
        defaultPanelPose(glm::dvec3(-100, -50, 0), glm::dvec3(300, 150, 0));
    const glm::dmat4 T_flat_local = glm::inverse(T_local_flat);
    EyeRender er = eyeRender(pose, fov, T_flat_local, W, H);
    ASSERT_EQ(er.camera.width, W);
    ASSERT_EQ(er.camera.height, H);
    EXPECT_EQ(er.fov.left, fov.left);
    EXPECT_EQ(er.fov.down, fov.down);
    const double tl = std::tan(fov.left), tr = std::tan(fov.right);
    const double tu = std::tan(fov.up), td = std::tan(fov.down);
    const glm::dmat3 R = glm::dmat3(T_flat_local) * glm::mat3_cast(pose.orientation);
    const glm::dvec3 eyeFlat = glm::dvec3(T_flat_local * glm::dvec4(pose.position, 1.0));
    for (int j : {0, H / 2, H - 1})
      for (int i : {0, W / 3, W - 1}) {
        glm::dvec3 dLocal(tl + (i + 0.5) * (tr - tl) / W, tu - (j + 0.5) * (tu - td) / H, -1.0);
        glm::dvec3 want = glm::normalize(R * dLocal);
        Ray ray = er.camera.pixelRay(i, j);
        EXPECT_NEAR(glm::length(ray.direction - want), 0.0, 1e-9) << i << "," << j;
        EXPECT_NEAR(glm::length(ray.origin - eyeFlat), 0.0, 1e-9);
      }
  }
}

TEST(XrEyeCamera, PanelPlacementOfSpec5) {
  // 600 mm wide: life-size, centred at (0, 0, -1.2) m, facing +z.
  glm::dmat4 T = defaultPanelPose(glm::dvec3(100, 0, 0), glm::dvec3(700, 200, 0));
  glm::dvec3 c = glm::dvec3(T * glm::dvec4(400, 100, 0, 1));
  EXPECT_NEAR(glm::length(c - glm::dvec3(0, 0, -1.2)), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(glm::dvec3(T * glm::dvec4(401, 100, 0, 1)) - c), 0.001, 1e-12);
  EXPECT_NEAR(glm::dvec3(T * glm::dvec4(0, 0, 1, 0)).z, 0.001, 1e-12);  // +z towards the user
  // 5 m wide: scaled to 2.5 m.
  T = defaultPanelPose(glm::dvec3(0, 0, 0), glm::dvec3(5000, 100, 0));
  EXPECT_NEAR(glm::length(glm::dvec3(T * glm::dvec4(5000, 0, 0, 0))), 2.5, 1e-12);
  // --panel-width 1.5
  T = defaultPanelPose(glm::dvec3(0, 0, 0), glm::dvec3(600, 100, 0), 1.5);
  EXPECT_NEAR(glm::length(glm::dvec3(T * glm::dvec4(600, 0, 0, 0))), 1.5, 1e-12);
}

TEST(XrBindings, ShippedFileParsesAndCoversTheProfiles) {
  auto t = loadXrBindings(std::nullopt);
  ASSERT_TRUE(t.ok()) << t.error().message();
  for (const char* p :
       {"khr/simple_controller", "valve/index_controller", "oculus/touch_controller",
        "htc/vive_controller", "microsoft/motion_controller"}) {
    auto it = t->find(std::string("/interaction_profiles/") + p);
    ASSERT_NE(it, t->end()) << p;
    EXPECT_FALSE(it->second.at("aim_pose").empty()) << p;
    EXPECT_FALSE(it->second.at("trigger").empty()) << p;
  }
  EXPECT_EQ(t->at("/interaction_profiles/valve/index_controller").at("next_tool").at(0),
            "/user/hand/right/input/a/click");
}

TEST(XrBindings, OverrideReplacesAndErrorsNameTheFile) {
  namespace fs = std::filesystem;
  fs::path f = fs::temp_directory_path() / ("thinvol-bindings-" + std::to_string(::getpid()));
  std::ofstream(f) << "[profiles.\"/interaction_profiles/valve/index_controller\"]\n"
                      "next_tool = [\"/user/hand/right/input/b/click\"]\nprevious_tool = []\n";
  XrBindingTable t = defaultXrBindings();
  ASSERT_TRUE(overlayXrBindings(f.string(), t).ok());
  const auto& index = t.at("/interaction_profiles/valve/index_controller");
  EXPECT_EQ(index.at("next_tool"), std::vector<std::string>{"/user/hand/right/input/b/click"});
  EXPECT_TRUE(index.at("previous_tool").empty());
  EXPECT_FALSE(index.at("trigger").empty());  // untouched
  std::ofstream(f) << "[profiles.\"/interaction_profiles/valve/index_controller\"]\n"
                      "teleport = [\"/user/hand/right/input/a/click\"]\n";
  auto r = overlayXrBindings(f.string(), t);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message().find(f.string()), std::string::npos);
  EXPECT_NE(r.error().message().find("teleport"), std::string::npos);
  fs::remove(f);
}

// The brush feedback: a rim fading inwards, a blue portion for a decreasing
// tool proportional to the strength, nothing inside, erased when the pointer
// leaves; the returned range covers every vertex it changed.
TEST(XrBrushFeedback, RimWithStrengthPortionAndErase) {
  auto phantom = makePhantom("scroll");
  ASSERT_TRUE(phantom.ok());
  Shell shell = Shell::build(phantom->mesh, 1.0, 1.0);
  interaction::BrushIndex index(shell.mesh.flat);
  glm::dvec3 lo, hi;
  shell.flatBounds(lo, hi);
  const glm::dvec3 c = 0.5 * (lo + hi);
  interaction::PointerRay ray{c + glm::dvec3(0, 0, 800), glm::dvec3(0, 0, -1)};
  interaction::ToolSettings tool;
  tool.sign = -1;
  tool.strength = 10.0;  // with pressure 0.5: half the rim coloured
  XrBrushFeedback fb(shell);
  const auto range = fb.update(index, ray, tool, 0.5);
  ASSERT_GT(range.count, 0u);
  int rim = 0, blue = 0, inner = 0;
  for (std::uint32_t v = 0; v < shell.vertexCount(); ++v) {
    const double w = interaction::brushWeight(ray, tool.shape, shell.mesh.flat[v]);
    const glm::vec4& o = shell.overlay[v];
    if (o.a > 0.0f) {
      EXPECT_TRUE(v >= range.first && v < range.first + range.count) << v;
      EXPECT_GT(w, 0.0) << v;
    }
    if (w <= 0.0) continue;
    const double u = std::sqrt(-std::log(w) / 2.0);
    if (u < 0.5) {
      ++inner;
      EXPECT_EQ(o.a, 0.0f) << v;  // the inside stays clear
    } else if (u > 0.8) {
      ++rim;
      EXPECT_GT(o.a, 0.3f) << v;
      const bool white = o.r == o.g && o.g == o.b, isBlue = o.r == 0.0f && o.g == 0.0f;
      EXPECT_TRUE(white || isBlue) << v;  // white rim or the blue portion, never red
      if (o.b > 0.0f && o.r == 0.0f) ++blue;
    }
  }
  ASSERT_GT(rim, 20);
  EXPECT_GT(inner, 0);
  EXPECT_NEAR(double(blue) / rim, 0.5, 0.15);
  // No pointer: every vertex back to the (empty) base overlay.
  const auto erased = fb.update(index, std::nullopt, tool, 0.0);
  EXPECT_EQ(erased.first, range.first);
  for (const auto& o : shell.overlay) EXPECT_EQ(o, glm::vec4(0.0f));
}

// The floor grid: a line every 0.25 m (brighter every metre), transparent
// between.
TEST(XrRoomLayers, FloorGrid) {
  const ImageRGBA g = floorGridImage(512, 4.0);  // 32 px per 0.25 m
  EXPECT_GT(g.at(0, 100).a, 0.0f);               // on the line x = 0
  EXPECT_GT(g.at(32, 100).a, 0.0f);              // x = 0.25 m
  EXPECT_EQ(g.at(16, 100).a, 0.0f);              // between lines
  EXPECT_GT(g.at(128, 100).a, g.at(32, 100).a);  // the metre line is brighter
  for (const auto& px : g.pixels) EXPECT_LE(std::max({px.r, px.g, px.b}), px.a);  // premultiplied
}

// The world-in-miniature's place: z up, 0.35 m across, beside the panel's
// right edge and below its centre, the pedestal from the floor to just
// under the box; random boxes and panel placements.
TEST(XrRoomLayers, MiniaturePlacement) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const glm::dvec3 boxLo(-100.0 * u(rng), -80.0 * u(rng), 10.0 * u(rng));
    const glm::dvec3 boxHi =
        boxLo + glm::dvec3(20.0 + 200.0 * u(rng), 20.0 + 200.0 * u(rng), 20.0 + 100.0 * u(rng));
    const glm::dvec3 flatLo(0.0, 10.0 * u(rng), 0.0);
    const glm::dvec3 flatHi(100.0 + 600.0 * u(rng), 50.0 + 100.0 * u(rng), 0.0);
    const glm::dmat4 T_local_flat = defaultPanelPose(flatLo, flatHi, 0.3 + 2.0 * u(rng));
    const double floorY = -1.2 - 0.6 * u(rng);
    const MiniaturePlacement p =
        miniaturePlacement(boxLo, boxHi, T_local_flat, flatLo, flatHi, floorY);
    const glm::dmat4& T = p.T_local_volume;
    const auto local = [&](const glm::dvec3& v) { return glm::dvec3(T * glm::dvec4(v, 1.0)); };
    const glm::dmat3 L(T);
    const double s = glm::length(L[0]);
    // A similarity: orthogonal columns of one length, no mirror; z up.
    EXPECT_NEAR(glm::length(L[1]), s, 1e-12);
    EXPECT_NEAR(glm::length(L[2]), s, 1e-12);
    EXPECT_NEAR(glm::dot(L[0], L[1]), 0.0, 1e-12);
    EXPECT_GT(glm::determinant(L), 0.0);
    EXPECT_NEAR(glm::length(L[2] / s - glm::dvec3(0, 1, 0)), 0.0, 1e-12);
    const glm::dvec3 e = boxHi - boxLo;
    EXPECT_NEAR(s * std::max({e.x, e.y, e.z}), kMiniatureSize, 1e-12);
    // Centred 0.5 m right of the panel's right edge, 0.35 m below its centre.
    const glm::dvec3 mid = 0.5 * (flatLo + flatHi);
    const glm::dvec3 edge(T_local_flat * glm::dvec4(flatHi.x, mid.y, 0.0, 1.0));
    const glm::dvec3 panel(T_local_flat * glm::dvec4(mid.x, mid.y, 0.0, 1.0));
    const glm::dvec3 c = local(0.5 * (boxLo + boxHi));
    EXPECT_NEAR(c.x - edge.x, kMiniatureRight, 1e-12);
    EXPECT_NEAR(panel.y - c.y, kMiniatureDrop, 1e-12);
    EXPECT_NEAR(c.z, edge.z, 1e-12);
    // The pedestal: from the floor to 1 cm under the box, inside its footprint.
    ASSERT_TRUE(p.pedestal.has_value());
    EXPECT_NEAR(local(p.pedestal->lo).y, floorY, 1e-9);
    EXPECT_NEAR(local(boxLo).y - local(p.pedestal->hi).y, kPedestalGap, 1e-9);
    EXPECT_GT(p.pedestal->lo.x, boxLo.x);
    EXPECT_LT(p.pedestal->hi.x, boxHi.x);
    EXPECT_GT(p.pedestal->lo.y, boxLo.y);
    EXPECT_LT(p.pedestal->hi.y, boxHi.y);
    EXPECT_LT(p.pedestal->lo.z, p.pedestal->hi.z);
    // A floor less than the gap under the box's bottom, at it or above it:
    // no pedestal (it would be upside down); a floor just more than the gap
    // under it: a pedestal of positive height. The box stays where it was.
    const double bottom = local(boxLo).y;
    for (double below : {0.5 * kPedestalGap, 0.0, -0.2}) {
      const MiniaturePlacement q =
          miniaturePlacement(boxLo, boxHi, T_local_flat, flatLo, flatHi, bottom - below);
      EXPECT_FALSE(q.pedestal.has_value()) << below;
      EXPECT_EQ(q.T_local_volume, p.T_local_volume);
    }
    const MiniaturePlacement q =
        miniaturePlacement(boxLo, boxHi, T_local_flat, flatLo, flatHi, bottom - 1.5 * kPedestalGap);
    ASSERT_TRUE(q.pedestal.has_value());
    EXPECT_LT(q.pedestal->lo.z, q.pedestal->hi.z);
    EXPECT_NEAR(local(q.pedestal->hi).y - local(q.pedestal->lo).y, 0.5 * kPedestalGap, 1e-9);
  }
}

// The tablet above the left grip, and the aim ray's hit in its pixels.
TEST(XrTabletGeometry, PoseAndHit) {
  EyePose grip;
  grip.position = {-0.2, -0.3, -0.4};
  grip.orientation = glm::normalize(glm::dquat(0.9, 0.1, -0.2, 0.05));
  const EyePose t = XrTabletGeometry::pose(grip);
  const glm::dvec3 n = t.orientation * glm::dvec3(0, 0, 1);
  const glm::dvec3 xAxis = t.orientation * glm::dvec3(1, 0, 0);
  const glm::dvec3 yAxis = t.orientation * glm::dvec3(0, 1, 0);
  // From 0.3 m in front of the quad, straight at a point 5 cm right and
  // 10 cm up of its centre: pixel (200 + 100, 300 - 200).
  const glm::dvec3 target = t.position + 0.05 * xAxis + 0.1 * yAxis;
  auto h = XrTabletGeometry::hit(t, target + 0.3 * n, -n);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(h->x, 300.0, 1e-9);
  EXPECT_NEAR(h->y, 100.0, 1e-9);
  // Obliquely at the same point.
  const glm::dvec3 from = target + 0.2 * n + 0.1 * xAxis - 0.05 * yAxis;
  h = XrTabletGeometry::hit(t, from, glm::normalize(target - from));
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(h->x, 300.0, 1e-9);
  EXPECT_NEAR(h->y, 100.0, 1e-9);
  // Beside the quad, away from it, parallel to it: no hit.
  EXPECT_FALSE(XrTabletGeometry::hit(t, t.position + 0.11 * xAxis + 0.3 * n, -n));
  EXPECT_FALSE(XrTabletGeometry::hit(t, t.position + 0.3 * n, n));
  EXPECT_FALSE(XrTabletGeometry::hit(t, t.position + 0.3 * n, xAxis));
}

// The left thumbstick as a layer detent: one step per flick past 0.7 of
// either sign, none while held, the next only after it came back inside 0.3.
TEST(XrInput, StickFlickStepsOncePerFlick) {
  StickFlick f;
  EXPECT_EQ(f.update(0.0f), 0);
  EXPECT_EQ(f.update(0.69f), 0);
  EXPECT_EQ(f.update(0.75f), 1);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(f.update(1.0f), 0);  // held
  EXPECT_EQ(f.update(0.4f), 0);   // not back inside 0.3
  EXPECT_EQ(f.update(0.9f), 0);
  EXPECT_EQ(f.update(0.1f), 0);   // re-armed
  EXPECT_EQ(f.update(-0.8f), -1);
  EXPECT_EQ(f.update(0.8f), 0);   // straight across: not re-armed on the way
  EXPECT_EQ(f.update(0.0f), 0);
  EXPECT_EQ(f.update(0.8f), 1);
}

// The labels' quad covers M_flat's box on the panel: its corners are the
// box's corners placed by T_local_flat (turned, scaled, moved), and the
// labels' camera maps that box onto the whole image.
TEST(XrRoomLayers, PanelLabelsCoverTheFlatBox) {
  const glm::dvec3 lo(-120, 30, -2), hi(260, 130, 3);
  glm::dmat4 T = defaultPanelPose(lo, hi, 0.9);
  T = glm::rotate(glm::dmat4(1.0), 0.4, glm::normalize(glm::dvec3(0.3, 1.0, 0.2))) * T;
  T[3] += glm::dvec4(0.2, -0.1, 0.3, 0.0);
  const PanelOverlayPlace p = panelOverlayPlace(T, lo, hi);
  EXPECT_NEAR(p.size.x, 0.9, 1e-12);
  EXPECT_NEAR(p.size.y, 0.9 * 100.0 / 380.0, 1e-12);
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) {
      const glm::dvec3 quadCorner =
          p.pose.position + p.pose.orientation * glm::dvec3(0.5 * sx * p.size.x, 0.5 * sy * p.size.y, 0);
      const glm::dvec3 flat(sx < 0 ? lo.x : hi.x, sy < 0 ? lo.y : hi.y, 0.0);
      const glm::dvec3 want(T * glm::dvec4(flat, 1.0));
      EXPECT_LT(glm::length(quadCorner - want), 1e-9) << sx << " " << sy;
    }
  const Camera c = panelLabelCamera(lo, hi);
  EXPECT_EQ(c.width, kPanelLabelPixels);
  EXPECT_EQ(c.height, int(std::lround(kPanelLabelPixels * 100.0 / 380.0)));
  const Ray first = c.pixelRay(0, 0), last = c.pixelRay(c.width - 1, c.height - 1);
  EXPECT_NEAR(first.origin.x, lo.x + 0.5 * 380.0 / c.width, 1e-9);
  EXPECT_NEAR(first.origin.y, hi.y - 0.5 * 100.0 / c.height, 1e-9);
  EXPECT_NEAR(last.origin.x, hi.x - 0.5 * 380.0 / c.width, 1e-9);
  // A tall, narrow box: the longer side has the pixels, the other at least 64.
  const Camera tall = panelLabelCamera(glm::dvec3(0), glm::dvec3(1, 1000, 0));
  EXPECT_EQ(tall.height, kPanelLabelPixels);
  EXPECT_EQ(tall.width, 64);
}

}  // namespace

}  // namespace thinvol::app
