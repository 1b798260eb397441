// The stability stress (issue 6 item 3): every random case goes through the
// frames (Shell::build), the CPU reference and, for every n-th case, the GPU
// thin pass; non-finite outputs are counted (must be 0), fallbacks per kind,
// and the GPU's float32 frames (frames.glsl in the frame probe) are compared
// with the double reference's: the angle between the transformed rays.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "BenchContext.hpp"
#include "FrameProbe.hpp"
#include "StressCases.hpp"
#include "scene/CpuRenderer.hpp"
#include "scene/Shell.hpp"

namespace thinvol::bench {

namespace {

bool finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::uint64_t nonFinitePixels(const ImageRGBA& image) {
  std::uint64_t n = 0;
  for (const glm::vec4& p : image.pixels)
    if (!std::isfinite(p.r) || !std::isfinite(p.g) || !std::isfinite(p.b) || !std::isfinite(p.a))
      ++n;
  return n;
}

double angleBetween(const glm::dvec3& a, const glm::dvec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// A probe sample and what the double reference makes of it.
struct ProbeSample {
  FrameProbeCase input;
  glm::dvec3 reference;
  bool nearThreshold = false;  // the double frame is within 10x of a fallback threshold
  int caseIndex = 0;
};

}  // namespace

Result<void> runStability(BenchContext& ctx, nlohmann::json& out) {
  const int cases = ctx.sizes.stressCases;
  std::mt19937_64 rng(ctx.config.seed);
  FallbackCounts fallbacks, probeFallbacks;
  std::uint64_t cpuHit = 0, gpuCovered = 0;
  std::vector<double> gpuCpuRmse;  // per GPU-rendered case, 8-bit units
  std::uint64_t nfFrames = 0, nfCpu = 0, nfGpu = 0, nfProbe = 0, nfReference = 0;
  std::uint64_t cpuRenders = 0, gpuRenders = 0;
  std::map<std::string, int> perKind;
  std::vector<ProbeSample> samples;
  std::vector<std::string> firstNonFinite;
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < cases; ++i) {
    StressCase c = makeStressCase(i, rng);
    ++perKind[c.kind];
    Shell shell = Shell::build(c.mesh, 0.0, 0.0);
    shell.front = c.front;
    shell.back = c.back;
    fallbacks += shell.fallbacks;
    std::uint64_t bad = 0;
    for (std::size_t v = 0; v < shell.vertexCount(); ++v) {
      const Frame& f = shell.frames[v];
      if (!finite(shell.normals[v]) || !finite(f.x) || !finite(f.y) || !finite(f.n)) ++bad;
    }
    nfFrames += bad;

    CpuRenderOptions cro;
    cro.threads = 1;
    CpuRenderStats st;
    ImageRGBA cpu = renderThinCpu(c.volume, shell, c.camera, c.params, cro, &st);
    ++cpuRenders;
    cpuHit += st.raysHit;
    std::uint64_t badCpu = st.nonFinite + nonFinitePixels(cpu);
    nfCpu += badCpu;
    fallbacks += st.fallbacks;

    std::uint64_t badGpu = 0;
    if (ctx.gpu && i % ctx.sizes.stressGpuEvery == 0) {
      TV_TRY(ctx.gpu->setVolume(c.volume));
      TV_TRY(ctx.gpu->setShell(shell));
      auto img = ctx.gpu->renderThin(c.camera, c.params);
      if (!img) return img.error();
      ++gpuRenders;
      badGpu = nonFinitePixels(*img);
      for (const glm::vec4& px : img->pixels) gpuCovered += px.a > 0.0f ? 1 : 0;
      gpuCpuRmse.push_back(compareImages(*img, cpu).rmse);
      nfGpu += badGpu;
    }
    if ((bad || badCpu || badGpu) && firstNonFinite.size() < 10) {
      char line[200];
      std::snprintf(
          line, sizeof line,
          "case %d (%s, %s segments, scale %.3g, offset %.3g, view %.2f deg): frames %llu, "
          "cpu %llu, gpu %llu",
          i, c.kind.c_str(), c.segment.c_str(), c.scale, c.offset, c.viewDegrees,
          (unsigned long long)bad, (unsigned long long)badCpu, (unsigned long long)badGpu);
      firstNonFinite.push_back(line);
    }

    // Probe points: random faces and barycentrics, r̄ the camera's direction
    // bent by up to the view's angle.
    std::uniform_int_distribution<std::size_t> face(0, shell.mesh.faces.size() - 1);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    const glm::dvec3 forward = glm::normalize(c.camera.target - c.camera.eye);
    for (int k = 0; k < 8; ++k) {
      const Face& f = shell.mesh.faces[face(rng)];
      double a = u01(rng), b = u01(rng);
      if (a + b > 1.0) a = 1.0 - a, b = 1.0 - b;
      if (k == 0) a = 1.0, b = 0.0;  // a vertex exactly
      // Edge midpoints: where the normals of a 180° crease cancel exactly.
      if (k == 1) a = 0.5, b = 0.5;
      if (k == 2) a = 0.0, b = 0.5;
      glm::dvec3 w(a, b, 1.0 - a - b);
      ProbeSample s;
      s.caseIndex = i;
      s.input.a = shell.frames[f[0]];
      s.input.b = shell.frames[f[1]];
      s.input.c = shell.frames[f[2]];
      s.input.bary = w;
      s.input.faceNormal =
          faceNormal(shell.mesh.curved[f[0]], shell.mesh.curved[f[1]], shell.mesh.curved[f[2]]);
      s.input.rbar = forward;
      Frame cp = interpolateFrame(s.input.a, s.input.b, s.input.c, w, s.input.faceNormal,
                                  &probeFallbacks, shell.tolerances);
      s.reference = glm::normalize(transformRay(cp, forward));
      if (!finite(s.reference)) ++nfReference;
      glm::dvec3 n = w.x * s.input.a.n + w.y * s.input.b.n + w.z * s.input.c.n;
      glm::dvec3 x = w.x * s.input.a.x + w.y * s.input.b.x + w.z * s.input.c.x;
      double ln = glm::length(n);
      double lx = glm::length(x - glm::dot(x, cp.n) * cp.n);
      s.nearThreshold =
          ln < 10.0 * shell.tolerances.zeroNormal || lx < 10.0 * shell.tolerances.parallelTangent;
      samples.push_back(s);
    }
    if ((i + 1) % std::max(1, cases / 4) == 0)
      ctx.log("stability: " + std::to_string(i + 1) + "/" + std::to_string(cases) + " cases");
  }

  // The GPU's float frames: the thin pass's frames.glsl in the frame probe.
  double maxErr = 0.0, maxErrRegular = 0.0;
  std::vector<double> errs;
  std::string probeSource = "none (no Vulkan device)";
  if (ctx.gpu) {
    FrameProbe probe(ctx.gpu->device());
    std::vector<FrameProbeCase> in;
    for (const auto& s : samples) in.push_back(s.input);
    auto rays = probe.run(in, FrameTolerances{});
    if (!rays) return rays.error();
    probeSource = "gpu: shaders/frames.glsl in shaders/frame_probe.comp";
    for (std::size_t k = 0; k < samples.size(); ++k) {
      glm::dvec3 r((*rays)[k]);
      if (!finite(r)) {
        ++nfProbe;
        continue;
      }
      double e = angleBetween(r, samples[k].reference);
      errs.push_back(e);
      maxErr = std::max(maxErr, e);
      if (!samples[k].nearThreshold) maxErrRegular = std::max(maxErrRegular, e);
    }
  }
  std::sort(errs.begin(), errs.end());
  auto quantile = [&](double q) {
    return errs.empty() ? 0.0 : errs[std::min(errs.size() - 1, std::size_t(q * errs.size()))];
  };
  std::uint64_t nonfinite = nfFrames + nfCpu + nfGpu + nfProbe + nfReference;
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json fb = nlohmann::json::object();
  for (int k = 0; k < kFallbackCount; ++k)
    fb[std::string(toString(Fallback(k)))] = fallbacks[Fallback(k)];
  nlohmann::json pfb = nlohmann::json::object();
  for (int k = 0; k < kFallbackCount; ++k)
    pfb[std::string(toString(Fallback(k)))] = probeFallbacks[Fallback(k)];
  nlohmann::json kinds = nlohmann::json::object();
  for (const auto& [k, n] : perKind) kinds[k] = n;
  out["stability"] = {
      {"cases", cases},
      {"nonfinite", nonfinite},
      {"fallbacks", fb},
      {"max_dir_err_rad", maxErr},
      {"max_dir_err_rad_regular", maxErrRegular},
      {"dir_err_rad_p50", quantile(0.5)},
      {"dir_err_rad_p999", quantile(0.999)},
      {"probe_samples", samples.size()},
      {"probe", probeSource},
      {"nonfinite_by_stage",
       {{"frames", nfFrames},
        {"cpu_render", nfCpu},
        {"gpu_render", nfGpu},
        {"gpu_frame_probe", nfProbe},
        {"double_frame_probe", nfReference}}},
      {"probe_fallbacks", pfb},
      {"cpu_renders", cpuRenders},
      {"cpu_pixels_hit", cpuHit},
      {"gpu_cpu_rmse_median", gpuCpuRmse.empty() ? 0.0 : median(gpuCpuRmse)},
      {"gpu_cpu_rmse_max",
       gpuCpuRmse.empty() ? 0.0 : *std::max_element(gpuCpuRmse.begin(), gpuCpuRmse.end())},
      {"gpu_pixels_covered", gpuCovered},
      {"gpu_renders", gpuRenders},
      {"cases_per_kind", kinds},
      {"first_nonfinite_cases", firstNonFinite},
      {"seed", ctx.config.seed},
      {"seconds", seconds}};
  char line[200];
  std::snprintf(line, sizeof line,
                "stability: %d cases, %llu non-finite, max ray-direction error %.3g rad (%.3g away "
                "from fallback thresholds), %.1f s",
                cases, (unsigned long long)nonfinite, maxErr, maxErrRegular, seconds);
  ctx.log(line);
  return {};
}

}  // namespace thinvol::bench
