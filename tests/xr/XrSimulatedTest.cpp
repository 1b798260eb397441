// `thinvol xr` on Monado's simulated HMD (SIMULATED_ENABLE=1, null
// compositor): the session runs N frames and exits 0 with zero validation
// messages, and each eye's swapchain contents equal `thinvol render` of
// the same eye, reconstructed here from the pose and field of view that
// views.json reports (≤ 1/255 RMSE).
#include <algorithm>
#include <cstdio>

#include "XrTestUtil.hpp"
#include "scene/Image.hpp"

namespace thinvol::test {

namespace {

class XrSimulated : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = fs::temp_directory_path() /
          (std::string("thinvol-xr-") + info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir);
  }
  XrRun run(const std::string& env, const std::vector<std::string>& args) {
    std::string cmd = env + " " + commandLine(args) + " </dev/null >" +
                      quote((dir / "out.txt").string()) + " 2>" + quote((dir / "err.txt").string());
    int status = std::system(cmd.c_str());
    XrRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurpFile(dir / "out.txt");
    r.err = slurpFile(dir / "err.txt");
    return r;
  }
};

std::string csv(const glm::dvec3& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g", v.x, v.y, v.z);
  return buf;
}

TEST_F(XrSimulated, EyesEqualTheRendererAtTheReportedPoses) {
  SKIP_WITHOUT_MONADO();
  const int W = 48, H = 40;
  const fs::path cap = dir / "capture";
  XrRun r =
      run(xrEnvironment(Driver::Simulated),
          {"xr", "--demo", "scroll", "--mode", "mip", "--frames", "3", "--panel-width", "2",
           "--eye-size", std::to_string(W) + "x" + std::to_string(H), "--capture", cap.string()});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  expectNoValidationMessages(r);
  ASSERT_TRUE(fs::exists(cap / "views.json")) << r.err;
  const json v = readJson(cap / "views.json");
  EXPECT_EQ(v.at("frames_rendered").get<int>(), 3);
  // The projection layer, the floor grid and the classical-view miniature
  // (quad layers; the core validation layer checks their structs).
  EXPECT_EQ(v.at("layers").get<int>(), 3);
  const glm::dmat4 T_flat_local =
      glm::inverse(matrixOf(v.at("panel").at("T_local_flat_column_major")));
  // Spec §5: the panel's centre at (0, 0, -1.2) m; --panel-width 2 makes
  // the scroll fill most of the view.
  const glm::dvec3 centre = vec3Of(v.at("panel").at("centre_local"));
  EXPECT_NEAR(glm::length(centre - glm::dvec3(0, 0, -1.2)), 0.0, 1e-9);

  ASSERT_EQ(v.at("views").size(), 2u);
  for (const json& eye : v.at("views")) {
    const std::string name = eye.at("eye");
    SCOPED_TRACE(name);
    const PoseJ pose = poseOf(eye.at("pose"));
    const json& fr = eye.at("fov_rendered");
    const json& rt = eye.at("fov_runtime");
    const double tl = std::tan(fr.at("left").get<double>()),
                 tr = std::tan(fr.at("right").get<double>());
    const double tu = std::tan(fr.at("up").get<double>()),
                 td = std::tan(fr.at("down").get<double>());
    // Square pixels, and the rendered frustum covers the runtime's (up to
    // half a pixel of snapping).
    const double p = (tr - tl) / W;
    EXPECT_NEAR((tu - td) / H, p, 1e-9);
    const double eps = 0.51 * p;
    EXPECT_LE(tl, std::tan(rt.at("left").get<double>()) + eps);
    EXPECT_GE(tr, std::tan(rt.at("right").get<double>()) - eps);
    EXPECT_GE(tu, std::tan(rt.at("up").get<double>()) - eps);
    EXPECT_LE(td, std::tan(rt.at("down").get<double>()) + eps);

    // The symmetric camera whose pixel grid holds the eye's, in M_flat's frame.
    const long bigW = std::lround(2.0 * std::max(std::abs(tl), std::abs(tr)) / p);
    const long bigH = std::lround(2.0 * std::max(std::abs(tu), std::abs(td)) / p);
    const int cropX = int(std::lround(tl / p + 0.5 * bigW));
    const int cropY = int(std::lround(0.5 * bigH - tu / p));
    const glm::dmat3 R(T_flat_local);
    const glm::dvec3 eyeFlat = glm::dvec3(T_flat_local * glm::dvec4(pose.position, 1.0));
    const glm::dvec3 forward = glm::normalize(R * (pose.orientation * glm::dvec3(0, 0, -1)));
    const glm::dvec3 up = glm::normalize(R * (pose.orientation * glm::dvec3(0, 1, 0)));
    const double fovY = glm::degrees(2.0 * std::atan(0.5 * bigH * p));
    const json& cam = eye.at("camera");
    EXPECT_EQ(cam.at("width").get<long>(), bigW);
    EXPECT_EQ(cam.at("height").get<long>(), bigH);
    EXPECT_EQ(cam.at("crop").at(0).get<int>(), cropX);
    EXPECT_EQ(cam.at("crop").at(1).get<int>(), cropY);

    const fs::path ref = dir / (name + "-ref.png");
    XrRun rr = run("THINVOL_VALIDATION=1",
                   {"render", "--demo", "scroll", "--mode", "mip", "--opaque", "--eye",
                    csv(eyeFlat), "--target", csv(eyeFlat + 1000.0 * forward), "--up", csv(up),
                    "--fov", std::to_string(fovY), "--size",
                    std::to_string(bigW) + "x" + std::to_string(bigH), "-o", ref.string()});
    ASSERT_EQ(rr.code, 0) << rr.err;
    auto big = readPngRGBA(ref);
    auto shot = readPngRGBA(cap / (name + ".png"));
    ASSERT_TRUE(big.ok() && shot.ok());
    ASSERT_EQ(shot->width, W);
    ASSERT_EQ(shot->height, H);
    ImageRGBA crop(W, H);
    int lit = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        crop.at(x, y) = big->at(cropX + x, cropY + y);
        const glm::vec4& s = shot->at(x, y);
        EXPECT_EQ(s.a, 1.0f);  // composited over black
        if (std::max({s.r, s.g, s.b}) > 2.0f / 255.0f) ++lit;
      }
    // The panel's text is in view (a black image would equal anything dark).
    EXPECT_GT(lit, 8);
    const ImageDiff d = compareImages(crop, *shot);
    EXPECT_LE(d.rmse, 1.0) << "max abs " << d.maxAbs;
    std::printf("[ xr eye %s ] %dx%d of %ldx%ld, RMSE %.3f/255, max %.1f/255, %d lit pixels\n",
                name.c_str(), W, H, bigW, bigH, d.rmse, d.maxAbs, lit);
  }
}

// --session: a new session is written at exit; a second run continues it
// (no data options then) and saves it again; data options with a session
// folder that holds one are refused.
TEST_F(XrSimulated, SessionIsSavedAndContinued) {
  SKIP_WITHOUT_MONADO();
  const fs::path session = dir / "session";
  const std::vector<std::string> common = {"--frames", "2",         "--eye-size",
                                           "16x16",    "--session", session.string()};
  auto args = [&](std::vector<std::string> a) {
    a.insert(a.end(), common.begin(), common.end());
    return a;
  };
  XrRun first = run(xrEnvironment(Driver::Simulated), args({"xr", "--demo", "scroll"}));
  ASSERT_EQ(first.code, 0) << first.err;
  expectNoValidationMessages(first);
  ASSERT_TRUE(fs::exists(session / "session.json"));
  ASSERT_TRUE(fs::exists(session / "ray_lengths.csv"));
  const auto stamp = fs::last_write_time(session / "session.json");
  XrRun again = run(xrEnvironment(Driver::Simulated), args({"xr"}));
  ASSERT_EQ(again.code, 0) << again.err;
  expectNoValidationMessages(again);
  EXPECT_GE(fs::last_write_time(session / "session.json"), stamp);
  XrRun both = run(xrEnvironment(Driver::Simulated), args({"xr", "--demo", "scroll"}));
  EXPECT_EQ(both.code, 2) << both.err;
  EXPECT_NE(both.err.find("error: --session"), std::string::npos) << both.err;
}

// `thinvol` with no arguments starts the XR session when a runtime answers
// (the main job's first choice); SIGTERM ends it cleanly with exit 0.
TEST_F(XrSimulated, MainJobStartsTheXrSessionWhenARuntimeAnswers) {
  SKIP_WITHOUT_MONADO();
  XrRun r = run(xrEnvironment(Driver::Simulated) + " timeout --preserve-status -s TERM 20", {});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("starting the XR session"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("xr: "), std::string::npos) << r.err;  // the session's device line
  expectNoValidationMessages(r);
}

TEST_F(XrSimulated, NoRuntimeIsOneLineAndExitCode3) {
  XrRun r = run("XR_RUNTIME_JSON=" + quote((dir / "none.json").string()),
                {"xr", "--demo", "scroll", "--frames", "1"});
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("error: xr: no OpenXR runtime", 0), 0u) << r.err;
}

}  // namespace

}  // namespace thinvol::test
