#include "renderer/Renderer.hpp"

#include <cmath>

#include "ClassicalUniforms.hpp"
#include "ThinUniforms.hpp"
#include "renderer/VulkanCheck.hpp"

namespace thinvol::gpu {

namespace {

// The camera of scene/Camera.cpp as a clip-space matrix for M_flat points
// given relative to flatOrigin, computed in double. Vulkan's clip y points
// down, so row 0 (the top, as in pixelRay) gets y = -1. z = w/2 keeps every
// point in front of the eye inside the depth range and clips the rest.
glm::mat4 clipFromFlat(const Camera& c, const glm::dvec3& flatOrigin) {
  const glm::dvec3 forward = glm::normalize(c.target - c.eye);
  const glm::dvec3 right = glm::normalize(glm::cross(forward, c.up));
  const glm::dvec3 up = glm::cross(right, forward);
  const glm::dvec3 rel = flatOrigin - c.eye;  // the eye-relative offset of the origin
  glm::dvec3 rx, ry;
  glm::dvec4 rw(0.0);
  if (c.kind == Camera::Kind::Orthographic) {
    rx = right * (2.0 / c.orthoWidth);
    ry = -up * (2.0 / c.orthoHeight);
    rw = glm::dvec4(0.0, 0.0, 0.0, 1.0);
  } else {
    const double tanY = std::tan(0.5 * glm::radians(c.fovYDegrees));
    const double tanX = tanY * double(c.width) / double(c.height);
    rx = right / tanX;
    ry = -up / tanY;
    rw = glm::dvec4(forward, glm::dot(rel, forward));
  }
  glm::dvec4 row0(rx, glm::dot(rel, rx));
  glm::dvec4 row1(ry, glm::dot(rel, ry));
  glm::dvec4 row3 = rw;
  glm::dvec4 row2 = 0.5 * row3;
  if (c.kind == Camera::Kind::Orthographic) row2 = glm::dvec4(0.0, 0.0, 0.0, 0.5);
  glm::dmat4 m = glm::transpose(glm::dmat4(row0, row1, row2, row3));
  return glm::mat4(m);
}

}  // namespace

Result<std::unique_ptr<Renderer>> Renderer::create(const RendererOptions& options) {
  std::unique_ptr<Renderer> r(new Renderer());
  auto inst = Instance::create(options.instance);
  if (!inst) return inst.error();
  r->instance_ = std::move(*inst);
  auto dev = Device::create(*r->instance_, options.device);
  if (!dev) return dev.error();
  r->device_ = std::move(*dev);
  r->allocator_ = std::make_unique<MemoryAllocator>(*r->device_);
  r->thin_ = std::make_unique<ThinPass>(*r->device_, *r->allocator_);
  r->thin_->setHardwareTrilinear(options.hardwareTrilinear);
  r->classical_ = std::make_unique<ClassicalPass>(*r->device_, *r->allocator_);
  r->classical_->setHardwareTrilinear(options.hardwareTrilinear);
  r->volumeLimits_ = options.volumeLimits;
  return r;
}

Renderer::~Renderer() {
  if (device_) vkDeviceWaitIdle(device_->handle());
  target_.reset();
  shell_.reset();
  volume_.reset();
  classical_.reset();
  thin_.reset();
  allocator_.reset();
}

Result<void> Renderer::setVolume(const Volume& volume) {
  volume_.reset();  // free the old texture first: the budget counts it
  auto tex = VolumeTexture::upload(*device_, *allocator_, volume, volumeLimits_);
  if (!tex) return tex.error();
  volume_ = std::move(*tex);
  dims_ = volume.dims();
  origin_ = volume.origin();
  centre_ = volume.center();
  indexFromPhysical_ = glm::inverse(volume.indexToPhysicalLinear());
  minSpacing_ = volume.minSpacing();
  const glm::dmat3 m = volume.indexToPhysicalLinear();
  boxRadius_ = 0.0;
  for (int a = 0; a < 3; ++a) boxRadius_ += 0.5 * glm::length(m[a]) * double(dims_[a] - 1);
  if (shell_) thin_->bind(*volume_, *shell_);
  classical_->bind(*volume_, shell_ ? &*shell_ : nullptr);
  return {};
}

Result<void> Renderer::setShell(const Shell& shell) {
  CHECK_MSG(volume_.has_value(), "setVolume before setShell");
  shell_.reset();
  auto g = ShellGeometry::create(*device_, *allocator_, shell, centre_);
  if (!g) return g.error();
  shell_ = std::move(*g);
  tolerances_ = shell.tolerances;
  thin_->bind(*volume_, *shell_);
  classical_->bind(*volume_, &*shell_);
  return {};
}

Result<void> Renderer::updateShellVertices(const Shell& shell, std::uint32_t first,
                                           std::uint32_t count) {
  CHECK(shell_.has_value());
  return shell_->updateVertices(shell, first, count);
}

Result<void> Renderer::updateShellFaces(const Shell& shell, std::uint32_t firstFace,
                                        std::uint32_t faceCount) {
  CHECK(shell_.has_value());
  return shell_->updateFaces(shell, firstFace, faceCount);
}

Result<ImageRGBA> Renderer::renderThin(const Camera& camera, const RenderParams& params,
                                       GpuRenderStats* stats) {
  CHECK_MSG(volume_ && shell_, "setVolume and setShell before renderThin");
  TV_TRY(ensureTarget(camera));

  ThinUniforms u{};
  u.clipFromFlat = clipFromFlat(camera, shell_->flatOrigin());
  const glm::dvec3 forward = glm::normalize(camera.target - camera.eye);
  const bool perspective = camera.kind == Camera::Kind::Perspective;
  u.eye = glm::vec4(glm::vec3(camera.eye - shell_->flatOrigin()), perspective ? 1.0f : 0.0f);
  u.forward = glm::vec4(glm::vec3(forward), 0.0f);
  u.indexFromPhysical = glm::mat4(glm::mat3(indexFromPhysical_));
  u.gradientToPhysical = glm::mat4(glm::mat3(glm::transpose(indexFromPhysical_)));
  const glm::dvec3 originIndex = indexFromPhysical_ * (shell_->curvedOrigin() - origin_);
  u.dims = glm::vec4(glm::vec3(dims_), volume_->valueScale());
  u.originIndex = glm::vec4(glm::vec3(originIndex), 0.0f);
  u.tf = glm::vec4(float(params.tfMin), float(params.tfMax), float(params.iso),
                   float(params.opacityScale));
  const double h = std::max(1e-6, params.stepVoxels) * minSpacing_;
  u.march = glm::vec4(float(h), float(minSpacing_), float(params.earlyTerminationAlpha), 0.0f);
  u.mode = glm::ivec4(int(params.mode), params.isoRefinement, 0, 0);
  u.tol = glm::vec4(float(tolerances_.zeroNormal), float(tolerances_.parallelTangent), 0.0f, 0.0f);
  volume_->prepare(params, minSpacing_, u.ext);
  thin_->setUniforms(u);

  device_->submitOnce("thin pass", [&](VkCommandBuffer cmd) {
    thin_->record(cmd, *target_, *shell_);
    target_->recordReadback(cmd);
  });
  if (stats) stats->gpuMs = thin_->lastGpuMs();
  return target_->read();
}

Result<void> Renderer::ensureTarget(const Camera& camera) {
  if (target_ && target_->width() == camera.width && target_->height() == camera.height) return {};
  target_.reset();
  auto t = OffscreenTarget::create(*device_, *allocator_, camera.width, camera.height,
                                   thin_->renderPass());
  if (!t) return t.error();
  target_ = std::move(*t);
  return {};
}

Result<ImageRGBA> Renderer::renderClassical(const Camera& camera, const RenderParams& params,
                                            GpuRenderStats* stats) {
  CHECK_MSG(volume_.has_value(), "setVolume before renderClassical");
  TV_TRY(ensureTarget(camera));

  // Everything relative to the volume centre, as the shell's curved positions.
  const glm::dvec3 forward = glm::normalize(camera.target - camera.eye);
  const glm::dvec3 right = glm::normalize(glm::cross(forward, camera.up));
  const glm::dvec3 up = glm::cross(right, forward);
  const bool perspective = camera.kind == Camera::Kind::Perspective;
  const glm::dvec3 eye = camera.eye - centre_;
  // The depth test compares t / range: range bounds t over the volume box.
  const double range = 1.01 * (glm::length(eye) + boxRadius_) + 1.0;

  ClassicalUniforms u{};
  u.clipFromVolume = clipFromFlat(camera, centre_);
  u.indexFromPhysical = glm::mat4(glm::mat3(indexFromPhysical_));
  u.gradientToPhysical = glm::mat4(glm::mat3(glm::transpose(indexFromPhysical_)));
  u.eye = glm::vec4(glm::vec3(eye), perspective ? 1.0f : 0.0f);
  u.forward = glm::vec4(glm::vec3(forward), float(1.0 / range));
  if (perspective) {
    const double tanY = std::tan(0.5 * glm::radians(camera.fovYDegrees));
    const double tanX = tanY * double(camera.width) / double(camera.height);
    u.right = glm::vec4(glm::vec3(right * tanX), 0.0f);
    u.up = glm::vec4(glm::vec3(up * tanY), 0.0f);
  } else {
    u.right = glm::vec4(glm::vec3(right * (0.5 * camera.orthoWidth)), 0.0f);
    u.up = glm::vec4(glm::vec3(up * (0.5 * camera.orthoHeight)), 0.0f);
  }
  const glm::dvec3 centreIndex = indexFromPhysical_ * (centre_ - origin_);
  u.dims = glm::vec4(glm::vec3(dims_), volume_->valueScale());
  u.centreIndex = glm::vec4(glm::vec3(centreIndex), 0.0f);
  u.tf = glm::vec4(float(params.tfMin), float(params.tfMax), float(params.iso),
                   float(params.opacityScale));
  const double h = std::max(1e-6, params.stepVoxels) * minSpacing_;
  u.march = glm::vec4(float(h), float(minSpacing_), float(params.earlyTerminationAlpha), 0.0f);
  const bool surface = shell_.has_value() && params.drawSurface;
  u.mode = glm::ivec4(int(params.mode), params.isoRefinement, params.crop ? 1 : 0, surface ? 1 : 0);
  if (params.crop) {
    u.cropLo = glm::vec4(glm::vec3(params.crop->lo - centre_), 0.0f);
    u.cropHi = glm::vec4(glm::vec3(params.crop->hi - centre_), 0.0f);
  }
  u.viewport = glm::vec4(float(camera.width), float(camera.height), 0.0f, 0.0f);
  u.surfaceColor = glm::vec4(0.85f, 0.65f, 0.25f, 0.0f);  // renderClassicalCpu's
  volume_->prepare(params, minSpacing_, u.ext);
  classical_->setUniforms(u);

  Result<void> recorded;
  device_->submitOnce("classical pass", [&](VkCommandBuffer cmd) {
    recorded = classical_->record(cmd, *target_, shell_ ? &*shell_ : nullptr);
    if (recorded) target_->recordReadback(cmd);
  });
  TV_TRY(recorded);
  if (stats) stats->gpuMs = classical_->lastGpuMs();
  return target_->read();
}

}  // namespace thinvol::gpu
