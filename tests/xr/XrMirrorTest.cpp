// `thinvol xr --mirror` on the simulated HMD under a real X server (Xvfb,
// started here): the session runs its frames and exits 0 with zero
// validation messages, the mirror window appears (xdotool finds it by its
// title while the session runs), and --mirror-screenshot, the last image
// the window showed, equals the left eye's --capture (the same frame).
#include <fcntl.h>

#include "XrTestUtil.hpp"
#include "scene/Image.hpp"

namespace thinvol::test {

namespace {

bool haveTool(const char* tool) {
  return std::system((std::string("command -v ") + tool + " >/dev/null 2>&1").c_str()) == 0;
}

TEST(XrMirror, WindowShowsTheLeftEyeWithoutHoldingUpTheSession) {
  SKIP_WITHOUT_MONADO();
  if (!haveTool("Xvfb") || !haveTool("xdotool")) GTEST_SKIP() << "Xvfb or xdotool missing";
  const fs::path dir =
      fs::temp_directory_path() / ("thinvol-xr-mirror-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Xvfb on a display number it picks itself.
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  pid_t xvfb = ::fork();
  if (xvfb == 0) {
    ::close(fds[0]);
    int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
    const std::string fd = std::to_string(fds[1]);
    ::execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "640x480x24", "-nolisten",
             "tcp", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[1]);
  std::string number;
  char c;
  while (::read(fds[0], &c, 1) == 1 && c != '\n') number += c;
  ::close(fds[0]);
  ASSERT_FALSE(number.empty());
  const std::string display = ":" + number;

  const fs::path cap = dir / "capture", shot = dir / "mirror.png";
  const std::string cmd =
      "exec env DISPLAY=" + display + " " + xrEnvironment(Driver::Simulated) + " " +
      commandLine({"-v", "xr", "--demo", "scroll", "--mode", "mip", "--panel-width", "2",
                   "--eye-size", "48x40", "--frames", "40", "--mirror", "--mirror-screenshot",
                   shot.string(), "--capture", cap.string()}) +
      " </dev/null >" + quote((dir / "out.txt").string()) + " 2>" +
      quote((dir / "err.txt").string());
  const pid_t pid = spawnShell(cmd);
  ASSERT_GE(pid, 0);
  bool windowSeen = false, exited = false;
  int status = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(180);
  while (!exited && std::chrono::steady_clock::now() < until) {
    if (!windowSeen)
      windowSeen = std::system(("DISPLAY=" + display +
                                " xdotool search --name 'thinvol xr mirror' >/dev/null 2>&1")
                                   .c_str()) == 0;
    exited = ::waitpid(pid, &status, WNOHANG) == pid;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!exited) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
  }
  ::kill(xvfb, SIGTERM);
  ::waitpid(xvfb, nullptr, 0);
  XrRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurpFile(dir / "out.txt");
  r.err = slurpFile(dir / "err.txt");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  expectNoValidationMessages(r);
  EXPECT_TRUE(windowSeen) << r.err;
  EXPECT_NE(r.err.find("xr: mirror showed"), std::string::npos) << r.err;
  auto mirror = readPngRGBA(shot);
  auto left = readPngRGBA(cap / "left.png");
  ASSERT_TRUE(mirror.ok() && left.ok()) << r.err;
  ASSERT_EQ(mirror->width, 48);
  ASSERT_EQ(mirror->height, 40);
  int lit = 0;
  for (const auto& px : left->pixels)
    if (std::max({px.r, px.g, px.b}) > 2.0f / 255.0f) ++lit;
  EXPECT_GT(lit, 8);  // the panel's text is in view
  const ImageDiff d = compareImages(*left, *mirror);
  EXPECT_LE(d.rmse, 1.0) << "max " << d.maxAbs;
  std::printf("[ xr mirror ] 48x40, RMSE %.3f/255 against the left eye, max %.1f/255\n", d.rmse,
              d.maxAbs);
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace

}  // namespace thinvol::test
