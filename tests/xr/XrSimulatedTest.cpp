// `thinvol xr` on Monado's simulated HMD (SIMULATED_ENABLE=1, null
// compositor): the session runs N frames and exits 0 with zero validation
// messages, and each eye's swapchain contents equal the renderer's image of
// the same eye — the thin view with the world-in-miniature beside it —,
// reconstructed here from the pose, field of view and miniature that
// views.json reports (≤ 1/255 RMSE).
#include <algorithm>
#include <cstdio>

#include "SceneInputs.hpp"
#include "ViewOptions.hpp"
#include "XrTestUtil.hpp"
#include "renderer/Renderer.hpp"
#include "scene/Image.hpp"

namespace thinvol::test {

namespace {

class XrSimulated : public XrTestDir {
 protected:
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

TEST_F(XrSimulated, EyesEqualTheRendererAtTheReportedPoses) {
  SKIP_WITHOUT_MONADO();
  const int W = 48, H = 40;
  const fs::path cap = dir / "capture";
  XrRun r =
      run(xrEnvironment(Driver::Simulated),
          {"xr", "--demo", "scroll", "--mode", "mip", "--frames", "3", "--panel-width", "1",
           "--eye-size", std::to_string(W) + "x" + std::to_string(H), "--capture", cap.string()});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  expectNoValidationMessages(r);
  ASSERT_TRUE(fs::exists(cap / "views.json")) << r.err;
  const json v = readJson(cap / "views.json");
  EXPECT_EQ(v.at("frames_rendered").get<int>(), 3);
  // The projection layer and the floor grid (a quad layer; the core
  // validation layer checks its struct); the miniature is in the eyes.
  EXPECT_EQ(v.at("layers").get<int>(), 3);  // projection, floor, the panel's labels
  const glm::dmat4 T_flat_local =
      glm::inverse(matrixOf(v.at("panel").at("T_local_flat_column_major")));
  // Spec §5: the panel's centre at (0, 0, -1.2) m; at --panel-width 1 the
  // scroll fills the middle of the view and the miniature stands to its
  // right, 0.5 m beyond its edge.
  const glm::dvec3 centre = vec3Of(v.at("panel").at("centre_local"));
  EXPECT_NEAR(glm::length(centre - glm::dvec3(0, 0, -1.2)), 0.0, 1e-9);

  // The reference: the same scene and view options, rendered here by the
  // renderer (validation on) from the camera rebuilt from the pose and the
  // runtime's field of view that views.json reports.
  ::setenv("THINVOL_VALIDATION", "1", 1);
  app::SceneInputOptions in;
  in.demo = "scroll";
  in.quiet = true;
  auto scene = app::loadScene(in);
  ASSERT_TRUE(scene.ok());
  app::ViewOptions vo;
  vo.mode = "mip";
  auto view = app::resolveView(vo, *scene);
  ASSERT_TRUE(view.ok());
  Shell shell = Shell::build(std::move(scene->mesh), view->front, view->back);
  auto renderer = gpu::Renderer::create();
  ASSERT_TRUE(renderer.ok());
  ASSERT_TRUE((*renderer)->setVolume(scene->volume).ok());
  ASSERT_TRUE((*renderer)->setShell(shell).ok());

  // The frame's miniature, rebuilt from views.json.
  const json& mj = v.at("miniature");
  ASSERT_TRUE(mj.at("visible").get<bool>());
  gpu::Miniature mini;
  mini.worldFromVolume = matrixOf(mj.at("worldFromVolume_column_major"));
  mini.params = view->params;
  mini.params.drawSurface = mj.at("draw_surface").get<bool>();
  EXPECT_FALSE(mj.contains("crop"));
  mini.pedestal = Box{vec3Of(mj.at("pedestal").at("lo")), vec3Of(mj.at("pedestal").at("hi"))};
  mini.outline = mj.at("outline").get<bool>();
  // Fixed in the room: T_flat_local x T_local_volume.
  const glm::dmat4 T_local_volume = matrixOf(mj.at("T_local_volume_column_major"));
  const glm::dmat4 product = T_flat_local * T_local_volume;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      EXPECT_NEAR(product[c][r], mini.worldFromVolume[c][r],
                  1e-9 * (1.0 + std::abs(product[c][r])));
  int miniaturePixels = 0, litPanel = 0;

  ASSERT_EQ(v.at("views").size(), 2u);
  const glm::dmat3 R(T_flat_local);
  const glm::dquat rot = glm::quat_cast(R / glm::length(R[0]));
  for (const json& eye : v.at("views")) {
    const std::string name = eye.at("eye");
    SCOPED_TRACE(name);
    const PoseJ pose = poseOf(eye.at("pose"));
    const json& fr = eye.at("fov_rendered");
    const json& rt = eye.at("fov_runtime");
    // The runtime's frustum is rendered as it is (no widening, no snapping).
    for (const char* k : {"left", "right", "up", "down"})
      EXPECT_EQ(fr.at(k).get<double>(), rt.at(k).get<double>()) << k;
    const FovAngles fov{rt.at("left").get<double>(), rt.at("right").get<double>(),
                        rt.at("up").get<double>(), rt.at("down").get<double>()};
    // At 48 x 40 the simulated HMD's frustum has non-square pixels: the
    // camera is the runtime's frustum, not a square-pixel widening of it.
    const double pitchX = (std::tan(fov.angleRight) - std::tan(fov.angleLeft)) / W;
    const double pitchY = (std::tan(fov.angleUp) - std::tan(fov.angleDown)) / H;
    EXPECT_GT(std::abs(pitchX / pitchY - 1.0), 0.01);
    const glm::dvec3 eyeFlat = glm::dvec3(T_flat_local * glm::dvec4(pose.position, 1.0));
    const Camera cam = Camera::fromPose(eyeFlat, rot * pose.orientation, fov, W, H);
    EXPECT_NEAR(glm::length(vec3Of(eye.at("camera").at("eye")) - eyeFlat), 0.0, 1e-9);

    gpu::Frame frame{gpu::FrameKind::Thin, {cam}, view->params};
    frame.miniature = mini;
    auto refs = (*renderer)->renderViews(frame);
    ASSERT_TRUE(refs.ok()) << refs.error().message();
    const ImageRGBA* ref = &(*refs)[0];
    // Where the miniature shows: the pixels that differ from the thin view alone.
    auto thinOnly = (*renderer)->renderThin(cam, view->params);
    ASSERT_TRUE(thinOnly.ok());
    int eyeMiniature = 0;
    for (std::size_t k = 0; k < ref->pixels.size(); ++k)
      eyeMiniature += glm::any(glm::greaterThan(glm::abs(ref->pixels[k] - thinOnly->pixels[k]),
                                                glm::vec4(2.0f / 255.0f)));
    miniaturePixels += eyeMiniature;
    auto shot = readPngRGBA(cap / (name + ".png"));
    ASSERT_TRUE(shot.ok());
    ASSERT_EQ(shot->width, W);
    ASSERT_EQ(shot->height, H);
    ImageRGBA want(W, H);
    int lit = 0;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        // Premultiplied rgb is the colour over black; 8 bits as stored.
        const glm::vec4 c = glm::clamp(ref->at(x, y), 0.0f, 1.0f);
        want.at(x, y) = glm::vec4(glm::round(glm::vec3(c) * 255.0f) / 255.0f, 1.0f);
        const glm::vec4& s = shot->at(x, y);
        EXPECT_EQ(s.a, 1.0f);  // composited over black
        // The panel's own pixels (the thin view alone).
        const glm::vec4& t = thinOnly->at(x, y);
        if (std::max({s.r, s.g, s.b}) > 2.0f / 255.0f && std::max({t.r, t.g, t.b}) > 2.0f / 255.0f)
          ++lit;
      }
    litPanel += lit;
    const ImageDiff d = compareImages(want, *shot);
    EXPECT_LE(d.rmse, 1.0) << "max abs " << d.maxAbs;
    std::printf(
        "[ xr eye %s ] %dx%d, RMSE %.3f/255, max %.1f/255, %d lit panel pixels, %d of the "
        "miniature\n",
        name.c_str(), W, H, d.rmse, d.maxAbs, lit, eyeMiniature);
  }
  // The panel's text is in view (a black image would equal anything dark;
  // 4 to 11 of its pixels per eye at --panel-width 1, the simulated head
  // moves), and so is the miniature (its pixels are part of what was compared).
  EXPECT_GT(litPanel, 8);
  EXPECT_GT(miniaturePixels, 20);
  EXPECT_EQ((*renderer)->instance().warningCount() + (*renderer)->instance().errorCount(), 0u);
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
// A streamed OME-Zarr store (--streaming on): the session draws through the
// brick pool while the bricks arrive (no frame waits for them), and within
// 40 frames of the tiny store every brick is resident; no validation message.
TEST_F(XrSimulated, StreamedStoreBecomesResidentWithoutValidationMessages) {
  SKIP_WITHOUT_MONADO();
  const std::string bin = THINVOL_BINARY;
  ASSERT_EQ(std::system((quote(bin) + " demo scroll --out " + quote((dir / "scroll").string()) +
                         " >/dev/null 2>&1")
                            .c_str()),
            0);
  ASSERT_EQ(std::system((quote(bin) + " convert " + quote((dir / "scroll/volume.nrrd").string()) +
                         " --out " + quote((dir / "s.zarr").string()) +
                         " --chunk 32 --levels 3 >/dev/null 2>&1")
                            .c_str()),
            0);
  XrRun r = run(xrEnvironment(Driver::Simulated),
                {"xr", "--volume", (dir / "s.zarr").string(), "--curved",
                 (dir / "scroll/curved.obj").string(), "--flat", (dir / "scroll/flat.obj").string(),
                 "--streaming", "on", "--frames", "40", "--eye-size", "48x40"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  expectNoValidationMessages(r);
  EXPECT_NE(r.err.find("streaming "), std::string::npos) << r.err;
  const auto at = r.err.find("bricks resident");
  ASSERT_NE(at, std::string::npos) << r.err;
  // "..., R of W bricks resident": R == W.
  const std::string line = r.err.substr(0, at);
  const auto ofAt = line.rfind(" of ");
  const auto start = line.rfind(' ', ofAt - 1);
  const std::string resident = line.substr(start + 1, ofAt - start - 1);
  const std::string wanted = line.substr(ofAt + 4, line.size() - ofAt - 5);
  EXPECT_EQ(resident, wanted) << r.err;
  EXPECT_GT(std::stoi(wanted), 0);
}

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
