// XR selection (XrSelection, XrInteraction's select mode) driven by scripted
// aim poses and trigger values on the scroll phantom at the default panel
// placement. The oracle is computed here on its own: the aim ray meets the
// panel's plane (a point and a normal in LOCAL), the hit goes back into
// M_flat's frame, and a vertex is selected when its flat x and y lie between
// the two hits'. Vertices within 1e-6 mm of the rectangle's border may go
// either way (rounding); there are none or a few.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "XrBrushFeedback.hpp"
#include "XrEyeCamera.hpp"
#include "XrInteraction.hpp"
#include "XrSelection.hpp"
#include "interaction/Brush.hpp"
#include "scene/Phantoms.hpp"

namespace thinvol::app {

namespace {

constexpr double kBorder = 1e-6;  // mm

struct Scene {
  Shell shell;
  glm::dvec3 lo, hi;
  glm::dmat4 T_local_flat;
};

Scene scroll() {
  auto phantom = makePhantom("scroll");
  CHECK(phantom.ok());
  Scene s{Shell::build(phantom->mesh, 1.0, 1.0), {}, {}, {}};
  s.shell.flatBounds(s.lo, s.hi);
  s.T_local_flat = defaultPanelPose(s.lo, s.hi);
  return s;
}

// The aim pose at `origin` (LOCAL) looking at `target` (LOCAL).
XrHandPose aimFrom(const glm::dvec3& origin, const glm::dvec3& target) {
  const glm::dvec3 a(0, 0, -1), d = glm::normalize(target - origin);
  XrHandPose h;
  h.valid = true;
  h.pose.position = origin;
  const glm::dvec3 axis = glm::cross(a, d);
  const double s = glm::length(axis);
  h.pose.orientation =
      s < 1e-12 ? glm::dquat(1, 0, 0, 0) : glm::angleAxis(std::atan2(s, glm::dot(a, d)), axis / s);
  return h;
}

// The test's own ray/plane hit: the plane through T's origin with normal
// T's z axis, in LOCAL; back to M_flat's frame.
glm::dvec2 hitFlat(const XrHandPose& aim, const glm::dmat4& T) {
  const glm::dvec3 p0(T[3]), n = glm::normalize(glm::dvec3(T[2]));
  const glm::dvec3 d = aim.pose.orientation * glm::dvec3(0, 0, -1);
  const double t = glm::dot(n, p0 - aim.pose.position) / glm::dot(n, d);
  const glm::dvec3 hit = aim.pose.position + t * d;
  const glm::dvec3 f = glm::dvec3(glm::inverse(T) * glm::dvec4(hit, 1.0));
  return {f.x, f.y};
}

// Compares the mask with "flat xy between a and b"; returns the number of
// vertices inside (border vertices excluded from the comparison).
std::size_t expectRect(const Shell& shell, const interaction::SelectionMask& mask, glm::dvec2 a,
                       glm::dvec2 b, int& borderline) {
  const glm::dvec2 lo = glm::min(a, b), hi = glm::max(a, b);
  std::size_t inside = 0;
  for (std::size_t v = 0; v < shell.vertexCount(); ++v) {
    const glm::dvec3& p = shell.mesh.flat[v];
    const double margin = std::min({p.x - lo.x, hi.x - p.x, p.y - lo.y, hi.y - p.y});
    if (std::abs(margin) < kBorder) {
      ++borderline;
      continue;
    }
    const bool in = margin > 0.0;
    inside += in;
    EXPECT_EQ(mask[v] != 0, in) << "vertex " << v << " at (" << p.x << ", " << p.y << ")";
  }
  return inside;
}

XrInputState aimState(const XrHandPose& aim, float trigger) {
  XrInputState in;
  in.rightAim = aim;
  in.trigger = trigger;
  return in;
}

// Random drags: press at A, move in steps to B (the mask is the rectangle
// so far after every frame: live feedback), release; the overlay holds the
// highlight on exactly the selected vertices and the changed range covers
// every vertex whose overlay changed.
TEST(XrSelection, DragSelectsTheFlatVerticesInsideTheRectangleOfTheHits) {
  Scene sc = scroll();
  XrSelection sel(sc.shell);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int borderline = 0;
  std::size_t total = 0;
  for (int iter = 0; iter < 12; ++iter) {
    const glm::dvec3 eye(0.3 * (u(rng) - 0.5), 0.2 * (u(rng) - 0.5), -0.4 + 0.1 * u(rng));
    auto onPanel = [&] {
      const glm::dvec3 f(sc.lo.x + u(rng) * (sc.hi.x - sc.lo.x),
                         sc.lo.y + u(rng) * (sc.hi.y - sc.lo.y), 0.0);
      return glm::dvec3(sc.T_local_flat * glm::dvec4(f, 1.0));
    };
    const glm::dvec3 ta = onPanel(), tb = onPanel();
    const XrHandPose a = aimFrom(eye, ta);
    // The overlay before the drag (none before the first: the base, zero).
    std::vector<glm::vec4> before = sc.shell.overlay;
    if (before.empty()) before.assign(sc.shell.vertexCount(), glm::vec4(0.0f));
    sel.update(aimState(a, 0.0f), sc.T_local_flat);
    sel.update(aimState(a, 1.0f), sc.T_local_flat);
    ASSERT_TRUE(sel.dragging());
    const int steps = 4;
    for (int k = 1; k <= steps; ++k) {
      const XrHandPose m = aimFrom(eye, ta + (tb - ta) * (double(k) / steps));
      sel.update(aimState(m, 0.9f), sc.T_local_flat);
      expectRect(sc.shell, sel.mask(), hitFlat(a, sc.T_local_flat), hitFlat(m, sc.T_local_flat),
                 borderline);
    }
    const XrHandPose b = aimFrom(eye, tb);
    sel.update(aimState(b, 0.0f), sc.T_local_flat);
    EXPECT_FALSE(sel.dragging());
    const glm::dvec2 ha = hitFlat(a, sc.T_local_flat), hb = hitFlat(b, sc.T_local_flat);
    if (glm::length(tb - ta) < XrSelection::kClickMetres) {  // a click
      EXPECT_EQ(sel.count(), 0u);
      continue;
    }
    total += expectRect(sc.shell, sel.mask(), ha, hb, borderline);
    {
      EXPECT_EQ(sel.count(), std::size_t(std::count(sel.mask().begin(), sel.mask().end(), 1)));
      ASSERT_TRUE(sel.rect().has_value());
      EXPECT_NEAR(sel.rect()->x, ha.x, 1e-6);
      EXPECT_NEAR(sel.rect()->y, ha.y, 1e-6);
      EXPECT_NEAR(sel.rect()->z, hb.x, 1e-6);
      EXPECT_NEAR(sel.rect()->w, hb.y, 1e-6);
    }
    const auto r = sel.takeChanged();
    ASSERT_EQ(sc.shell.overlay.size(), sc.shell.vertexCount());
    for (std::uint32_t v = 0; v < sc.shell.vertexCount(); ++v) {
      const glm::vec4 want = sel.mask()[v] ? XrSelection::kSelected : glm::vec4(0.0f);
      ASSERT_EQ(sc.shell.overlay[v], want) << v;
      if (before[v] != sc.shell.overlay[v]) {
        ASSERT_TRUE(v >= r.first && v < r.first + r.count) << v;
      }
    }
    EXPECT_EQ(sel.takeChanged().count, 0u);  // taken
  }
  EXPECT_GT(total, 1000u);
  EXPECT_LT(borderline, 10);
  std::printf(
      "[ xr selection ] M_flat %.0f x %.0f mm, %zu vertices; %zu selected in 12 drags, "
      "%d on a border\n",
      sc.hi.x - sc.lo.x, sc.hi.y - sc.lo.y, sc.shell.vertexCount(), total, borderline);
}

// A press and release at (nearly) the same place clears; so does the
// tablet's clear. The overlay goes back to the base (here the user's own
// overlay, which the highlight was composed over).
TEST(XrSelection, ClickClearsAndTheBaseOverlayComesBack) {
  Scene sc = scroll();
  sc.shell.overlay.assign(sc.shell.vertexCount(), glm::vec4(0.0f, 0.2f, 0.0f, 0.2f));
  const std::vector<glm::vec4> user = sc.shell.overlay;
  XrSelection sel(sc.shell);
  const glm::dvec3 eye(0.0, 0.0, -0.4);
  auto at = [&](double fx, double fy) {
    const glm::dvec3 f(sc.lo.x + fx * (sc.hi.x - sc.lo.x), sc.lo.y + fy * (sc.hi.y - sc.lo.y), 0);
    return aimFrom(eye, glm::dvec3(sc.T_local_flat * glm::dvec4(f, 1.0)));
  };
  auto drag = [&](const XrHandPose& a, const XrHandPose& b) {
    sel.update(aimState(a, 0.0f), sc.T_local_flat);
    sel.update(aimState(a, 1.0f), sc.T_local_flat);
    sel.update(aimState(b, 1.0f), sc.T_local_flat);
    sel.update(aimState(b, 0.0f), sc.T_local_flat);
  };
  drag(at(0.3, 0.3), at(0.6, 0.7));
  ASSERT_GT(sel.count(), 100u);
  const auto g = sel.generation();
  for (std::size_t v = 0; v < user.size(); ++v)
    if (sel.mask()[v]) {
      ASSERT_EQ(sc.shell.overlay[v], XrSelection::kSelected + 0.6f * user[v]) << v;
    }
  // A click: 1 mm on a life-size panel.
  const double mm = 1.0 / (sc.hi.x - sc.lo.x);
  drag(at(0.5, 0.5), at(0.5 + mm, 0.5));
  EXPECT_EQ(sel.count(), 0u);
  EXPECT_GT(sel.generation(), g);
  EXPECT_FALSE(sel.rect().has_value());
  EXPECT_FALSE(sel.box().has_value());
  EXPECT_EQ(sc.shell.overlay, user);
  drag(at(0.3, 0.3), at(0.6, 0.7));
  ASSERT_GT(sel.count(), 100u);
  sel.clear();
  EXPECT_EQ(sel.count(), 0u);
  EXPECT_EQ(sc.shell.overlay, user);
}

// Expand on the scroll adds vertices of the neighbouring windings: every
// added vertex lies at a distance in [dMin, dMax] from the selection, every
// one left out does not (brute force); the crop box is selectionBox, which
// is the min / max of the selected M_curv positions.
TEST(XrSelection, ExpandAddsNeighboursWithinTheRangeAndTheCropBoxIsTheSelectionBox) {
  Scene sc = scroll();
  XrSelection sel(sc.shell);
  const glm::dvec3 eye(0.0, 0.0, -0.4);
  auto at = [&](double fx, double fy) {
    const glm::dvec3 f(sc.lo.x + fx * (sc.hi.x - sc.lo.x), sc.lo.y + fy * (sc.hi.y - sc.lo.y), 0);
    return aimFrom(eye, glm::dvec3(sc.T_local_flat * glm::dvec4(f, 1.0)));
  };
  sel.update(aimState(at(0.45, 0.4), 1.0f), sc.T_local_flat);
  sel.update(aimState(at(0.55, 0.6), 0.0f), sc.T_local_flat);
  ASSERT_GT(sel.count(), 10u);
  const interaction::SelectionMask before = sel.mask();
  const auto& curved = sc.shell.mesh.curved;
  // The box: selectionBox, and the selected vertices' own min / max.
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-lo);
  for (std::size_t v = 0; v < before.size(); ++v)
    if (before[v]) {
      lo = glm::min(lo, curved[v]);
      hi = glm::max(hi, curved[v]);
    }
  ASSERT_TRUE(sel.box().has_value());
  EXPECT_EQ(*sel.box(), *interaction::selectionBox(sc.shell, before));
  EXPECT_EQ(sel.box()->lo, lo);
  EXPECT_EQ(sel.box()->hi, hi);

  const double dMin = 1.0, dMax = 4.0;
  sel.expand(dMin, dMax);
  std::size_t added = 0;
  for (std::size_t v = 0; v < before.size(); ++v) {
    if (before[v]) {
      ASSERT_TRUE(sel.mask()[v]) << v;  // the selection stays
      continue;
    }
    double d2 = std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s < before.size(); ++s)
      if (before[s]) d2 = std::min(d2, interaction::squaredDistance(curved[v], curved[s]));
    const bool inRange = d2 >= dMin * dMin && d2 <= dMax * dMax;
    EXPECT_EQ(sel.mask()[v] != 0, inRange) << v << " at " << std::sqrt(d2) << " mm";
    added += sel.mask()[v] != 0;
  }
  EXPECT_GT(added, 0u);
  EXPECT_EQ(sel.count(), std::size_t(std::count(before.begin(), before.end(), 1)) + added);
  EXPECT_EQ(*sel.box(), *interaction::selectionBox(sc.shell, sel.mask()));
  std::printf("[ xr selection ] %zu selected, expand [%.1f, %.1f] mm added %zu\n",
              std::size_t(std::count(before.begin(), before.end(), 1)), dMin, dMax, added);
}

// In select mode the trigger selects and never paints (no stroke, lengths
// unchanged, no brush pointer); out of it, it paints again.
TEST(XrSelection, SelectModeTriggerDoesNotPaint) {
  Scene sc = scroll();
  interaction::BrushIndex index(sc.shell.mesh.flat);
  XrInteraction inter(sc.shell, index, {}, sc.T_local_flat);
  const glm::dvec3 eye(0.0, 0.0, -0.4);
  const glm::dvec3 c = glm::dvec3(sc.T_local_flat * glm::dvec4(0.5 * (sc.lo + sc.hi), 1.0));
  const glm::dvec3 dx(0.03, 0.02, 0.0);
  const std::vector<double> front = sc.shell.front;
  inter.setSelectMode(true);
  for (int k = 0; k <= 10; ++k) {
    const auto u = inter.update(aimState(aimFrom(eye, c - dx + dx * (0.2 * k)), k < 10), 0.02);
    EXPECT_FALSE(u.edited());
    EXPECT_FALSE(inter.pointer().has_value());
  }
  EXPECT_EQ(inter.strokes(), 0u);
  EXPECT_EQ(sc.shell.front, front);
  EXPECT_GT(inter.selection().count(), 10u);
  inter.setSelectMode(false);
  for (int k = 0; k < 5; ++k) inter.update(aimState(aimFrom(eye, c), k < 4), 0.02);
  EXPECT_EQ(inter.strokes(), 1u);
  EXPECT_NE(sc.shell.front, front);
  EXPECT_GT(inter.selection().count(), 10u);  // painting keeps the selection
}

// The brush circle draws over the selection's highlight and restores it:
// the selection rewrites a range under drawn feedback, the feedback takes
// it as its base, and erasing leaves exactly the selection's overlay.
TEST(XrSelection, BrushFeedbackComposesWithTheSelectionOverlay) {
  Scene sc = scroll();
  interaction::BrushIndex index(sc.shell.mesh.flat);
  XrSelection sel(sc.shell);
  XrBrushFeedback fb(sc.shell);
  const glm::dvec3 c = 0.5 * (sc.lo + sc.hi);
  interaction::PointerRay ray{c + glm::dvec3(0, 0, 800), glm::dvec3(0, 0, -1)};
  interaction::ToolSettings tool;
  tool.shape.angleDegrees = 3.0;
  auto drawn = fb.update(index, ray, tool, 1.0);
  ASSERT_GT(drawn.count, 0u);
  // A selection over the circle's centre, made while it is drawn.
  const glm::dvec3 a(c.x - 40, c.y - 20, 0), b(c.x + 40, c.y + 20, 0);
  sel.update(
      aimState(aimFrom(glm::dvec3(sc.T_local_flat * glm::dvec4(a, 1)) + glm::dvec3(0, 0, 0.3),
                       glm::dvec3(sc.T_local_flat * glm::dvec4(a, 1))),
               1.0f),
      sc.T_local_flat);
  sel.update(
      aimState(aimFrom(glm::dvec3(sc.T_local_flat * glm::dvec4(b, 1)) + glm::dvec3(0, 0, 0.3),
                       glm::dvec3(sc.T_local_flat * glm::dvec4(b, 1))),
               0.0f),
      sc.T_local_flat);
  ASSERT_GT(sel.count(), 10u);
  const auto r = sel.takeChanged();
  ASSERT_GT(r.count, 0u);
  fb.setBase(r.first, r.count);
  std::vector<glm::vec4> selOverlay(sc.shell.vertexCount());
  for (std::uint32_t v = 0; v < sc.shell.vertexCount(); ++v)
    selOverlay[v] = sel.mask()[v] ? XrSelection::kSelected : glm::vec4(0.0f);
  // Drawn over the highlight: a rim vertex inside the selection is brighter
  // than the highlight alone.
  fb.update(index, ray, tool, 1.0);
  int over = 0;
  for (std::uint32_t v = 0; v < sc.shell.vertexCount(); ++v)
    if (sel.mask()[v] && sc.shell.overlay[v] != selOverlay[v]) {
      EXPECT_GT(sc.shell.overlay[v].a, XrSelection::kSelected.a) << v;
      ++over;
    }
  EXPECT_GT(over, 0);
  fb.update(index, std::nullopt, tool, 0.0);
  EXPECT_EQ(sc.shell.overlay, selOverlay);
}

}  // namespace

}  // namespace thinvol::app
