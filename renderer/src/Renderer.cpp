#include "renderer/Renderer.hpp"

#include <cmath>

#include "ClassicalUniforms.hpp"
#include "CompositePass.hpp"
#include "ExternalTargetPass.hpp"
#include "FrameSubmitter.hpp"
#include "PassSetup.hpp"
#include "ThinUniforms.hpp"
#include "ViewUniforms.hpp"
#include "renderer/VulkanCheck.hpp"

namespace thinvol::gpu {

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
  r->external_ = std::make_unique<ExternalTargetPass>(*r->device_, *r->allocator_);
  r->submitter_ = std::make_unique<FrameSubmitter>(*r->device_);
  if (options.timestamps) r->queries_ = timestampQueries(*r->device_, "frame");
  r->volumeLimits_ = options.volumeLimits;
  r->gpuMemory_ = options.gpuMemory;
  r->uploadBytesPerFrame_ = options.uploadBytesPerFrame;
  return r;
}

Renderer::~Renderer() {
  if (device_) vkDeviceWaitIdle(device_->handle());
  submitter_.reset();
  external_.reset();
  composite_.reset();
  miniLayer_.reset();
  thinLayer_.reset();
  target_.reset();
  shell_.reset();
  volume_.reset();
  paged_.reset();
  classical_.reset();
  thin_.reset();
  allocator_.reset();
}

Result<void> Renderer::setVolume(const Volume& volume) {
  volume_.reset();  // free the old texture first: the budget counts it
  paged_.reset();
  auto tex = VolumeTexture::upload(*device_, *allocator_, volume, volumeLimits_);
  if (!tex) return tex.error();
  volume_ = std::move(*tex);
  SourceLevel space;
  space.dims = volume.dims();
  space.spacing = volume.spacing();
  space.origin = volume.origin();
  space.direction = volume.direction();
  setVolumeSpace(space);
  bindVolume();
  return {};
}

Result<void> Renderer::setPagedVolume(const PagedVolumeDesc& desc) {
  volume_.reset();
  paged_.reset();
  if (!device_->fragmentStores())
    return Error{ErrorCode::Unsupported, "gpu",
                 "paged volumes need fragmentStoresAndAtomics, which this device lacks"};
  const VkDeviceSize pool = desc.poolBytes > 0 ? desc.poolBytes : pagedMemoryLimit();
  auto pv = PagedVolume::create(*device_, *allocator_, desc, pool);
  if (!pv) return pv.error();
  paged_ = std::move(*pv);
  if (desc.uploadBytesPerFrame > 0) uploadBytesPerFrame_ = desc.uploadBytesPerFrame;
  uploadedThisFrame_ = 0;
  setVolumeSpace(desc.levels.front());
  bindVolume();
  return {};
}

VkDeviceSize Renderer::pagedMemoryLimit() const {
  return gpuMemory_ > 0 ? gpuMemory_ : device_->deviceLocalBudget() / 2;
}

Result<BrickUploadResult> Renderer::uploadBricks(std::span<const BrickUpload> bricks) {
  CHECK_MSG(paged_.has_value(), "setPagedVolume before uploadBricks");
  const VkDeviceSize left =
      uploadBytesPerFrame_ > uploadedThisFrame_ ? uploadBytesPerFrame_ - uploadedThisFrame_ : 0;
  auto r = paged_->upload(*device_, *allocator_, bricks, left);
  if (!r) return r.error();
  uploadedThisFrame_ += r->bytes;
  if (r->accepted > 0) ++volumeGeneration_;
  return r;
}

void Renderer::touchBricks(std::span<const BrickId> ids) {
  CHECK_MSG(paged_.has_value(), "setPagedVolume before touchBricks");
  paged_->touch(ids);
}

void Renderer::setVolumeSpace(const SourceLevel& level) {
  ++volumeGeneration_;
  dims_ = level.dims;
  origin_ = level.origin;
  const glm::dmat3 m = level.direction * glm::dmat3(glm::dvec3(level.spacing.x, 0, 0),
                                                    glm::dvec3(0, level.spacing.y, 0),
                                                    glm::dvec3(0, 0, level.spacing.z));
  centre_ = origin_ + m * (0.5 * glm::dvec3(dims_ - glm::ivec3(1)));
  indexFromPhysical_ = glm::inverse(m);
  minSpacing_ = std::min({level.spacing.x, level.spacing.y, level.spacing.z});
  boxRadius_ = 0.0;
  for (int a = 0; a < 3; ++a) boxRadius_ += 0.5 * glm::length(m[a]) * double(dims_[a] - 1);
}

void Renderer::bindVolume() {
  const VolumeBinding b = volumeBinding();
  if (shell_) thin_->bind(b, *shell_);
  classical_->bind(b, shell_ ? &*shell_ : nullptr);
}

void Renderer::prepareVolume(const RenderParams& p, MarchUniforms& u) {
  if (paged_)
    paged_->prepare(p, minSpacing_, u);
  else
    volume_->prepare(p, minSpacing_, u);
}

Result<void> Renderer::setShell(const Shell& shell) {
  CHECK_MSG(hasVolume(), "setVolume before setShell");
  shell_.reset();
  auto g = ShellGeometry::create(*device_, *allocator_, shell, centre_);
  if (!g) return g.error();
  shell_ = std::move(*g);
  ++shellGeneration_;
  tolerances_ = shell.tolerances;
  bindVolume();
  return {};
}

Result<void> Renderer::updateShellVertices(const Shell& shell, std::uint32_t first,
                                           std::uint32_t count) {
  CHECK(shell_.has_value());
  ++shellGeneration_;
  return shell_->updateVertices(shell, first, count);
}

Result<void> Renderer::updateShellFaces(const Shell& shell, std::uint32_t firstFace,
                                        std::uint32_t faceCount) {
  CHECK(shell_.has_value());
  ++shellGeneration_;
  return shell_->updateFaces(shell, firstFace, faceCount);
}

Result<ImageRGBA> Renderer::renderThin(const Camera& camera, const RenderParams& params,
                                       GpuRenderStats* stats) {
  CHECK_MSG(hasVolume() && shell_, "setVolume and setShell before renderThin");
  auto st = renderFrame(Frame{FrameKind::Thin, {camera}, params});
  if (!st) return st.error();
  if (stats) {
    stats->gpuMs = st->reused ? lastGpuMs_ : st->gpuMs;
    stats->paged = st->paged;
    stats->skippingPixels = st->skippingPixels;
  }
  return readView(0);
}

Result<ImageRGBA> Renderer::renderClassical(const Camera& camera, const RenderParams& params,
                                            GpuRenderStats* stats) {
  CHECK_MSG(hasVolume(), "setVolume before renderClassical");
  auto st = renderFrame(Frame{FrameKind::Classical, {camera}, params});
  if (!st) return st.error();
  if (stats) {
    stats->gpuMs = st->reused ? lastGpuMs_ : st->gpuMs;
    stats->paged = st->paged;
    stats->skippingPixels = st->skippingPixels;
  }
  return readView(0);
}

Result<std::vector<ImageRGBA>> Renderer::renderViews(const Frame& frame, FrameStats* stats) {
  auto st = renderFrame(frame);
  if (!st) return st.error();
  if (stats) *stats = *st;
  std::vector<ImageRGBA> images;
  for (int i = 0; i < int(frame.views.size()); ++i) {
    auto img = readView(i);
    if (!img) return img.error();
    images.push_back(std::move(*img));
  }
  return images;
}

Result<void> Renderer::ensureTarget(const Frame& frame) {
  const Camera& c = frame.views.front();
  const int layers = int(frame.views.size());
  if (target_ && target_->width() == c.width && target_->height() == c.height &&
      target_->layers() == layers)
    return {};
  target_.reset();
  thinLayer_.reset();
  miniLayer_.reset();
  lastFrame_.reset();
  haveImage_ = false;
  auto t = OffscreenTarget::create(*device_, *allocator_, c.width, c.height, layers);
  if (!t) return t.error();
  target_ = std::move(*t);
  return {};
}

void Renderer::setThinUniforms(const Frame& frame) {
  const RenderParams& params = frame.params;
  const Camera& camera = frame.views.front();
  ThinUniforms u{};
  // The per-view members live in the views block (views.glsl); these
  // copies of view 0 are not read by the shaders.
  u.clipFromFlat = clipFromOrigin(camera, shell_->flatOrigin());
  const bool perspective = camera.kind == Camera::Kind::Perspective;
  u.eye = glm::vec4(glm::vec3(camera.eye - shell_->flatOrigin()), perspective ? 1.0f : 0.0f);
  u.forward = glm::vec4(glm::vec3(camera.forward()), 0.0f);
  u.indexFromPhysical = glm::mat4(glm::mat3(indexFromPhysical_));
  u.gradientToPhysical = glm::mat4(glm::mat3(glm::transpose(indexFromPhysical_)));
  const glm::dvec3 originIndex = indexFromPhysical_ * (shell_->curvedOrigin() - origin_);
  u.dims = glm::vec4(glm::vec3(dims_), valueScale());
  u.originIndex = glm::vec4(glm::vec3(originIndex), 0.0f);
  u.tf = glm::vec4(float(params.tfMin), float(params.tfMax), float(params.iso),
                   float(params.opacityScale));
  const double h = std::max(1e-6, params.stepVoxels) * minSpacing_;
  u.march = glm::vec4(float(h), float(minSpacing_), float(params.earlyTerminationAlpha), 0.0f);
  u.mode = glm::ivec4(int(params.mode), params.isoRefinement, 0, 0);
  u.tol = glm::vec4(float(tolerances_.zeroNormal), float(tolerances_.parallelTangent), 0.0f, 0.0f);
  prepareVolume(params, u.ext);
  thin_->setUniforms(u);
  ViewsUniforms v{};
  for (std::size_t i = 0; i < frame.views.size(); ++i)
    v.views[i] = viewUniform(frame.views[i], shell_->flatOrigin());
  thin_->setViews(v);
}

void Renderer::setClassicalUniforms(const Frame& frame) {
  const RenderParams& params = frame.params;
  const Camera& camera = frame.views.front();
  // Everything relative to the volume centre, as the shell's curved positions.
  ClassicalUniforms u{};
  // The per-view members live in the views block (views.glsl); these
  // copies of view 0 are not read by the shaders.
  const ViewUniform v0 = viewUniform(camera, centre_);
  u.clipFromVolume = v0.clipFrom;
  u.eye = v0.eye;
  u.forward = v0.forward;
  u.right = v0.right;
  u.up = v0.up;
  u.viewport = v0.viewport;
  u.indexFromPhysical = glm::mat4(glm::mat3(indexFromPhysical_));
  u.gradientToPhysical = glm::mat4(glm::mat3(glm::transpose(indexFromPhysical_)));
  const glm::dvec3 centreIndex = indexFromPhysical_ * (centre_ - origin_);
  u.dims = glm::vec4(glm::vec3(dims_), valueScale());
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
  // rgb: renderClassicalCpu's surface colour; w: wireframe on.
  u.surfaceColor = glm::vec4(0.85f, 0.65f, 0.25f, params.wireframe ? 1.0f : 0.0f);
  prepareVolume(params, u.ext);
  classical_->setUniforms(u);
  ViewsUniforms v{};
  for (std::size_t i = 0; i < frame.views.size(); ++i) {
    // The depth test compares t / range: range bounds t over the volume box.
    const double range = 1.01 * (glm::length(frame.views[i].eye - centre_) + boxRadius_) + 1.0;
    v.views[i] = viewUniform(frame.views[i], centre_, range);
  }
  classical_->setViews(v);
}

double Renderer::readTimestamps() const {
  if (!queries_) return -1.0;
  std::array<std::uint64_t, 2> ts{};
  VkResult r = vkGetQueryPoolResults(device_->handle(), queries_.get(), 0, 2, sizeof(ts), ts.data(),
                                     sizeof(std::uint64_t), VK_QUERY_RESULT_64_BIT);
  if (r != VK_SUCCESS) return -1.0;
  const std::uint32_t bits = device_->timestampValidBits();
  const std::uint64_t mask = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
  const std::uint64_t ticks = ((ts[1] & mask) - (ts[0] & mask)) & mask;
  return double(ticks) * double(device_->properties().limits.timestampPeriod) * 1e-6;
}

Result<FrameStats> Renderer::renderFrame(const Frame& frame, std::span<const ExternalImage> outputs,
                                         const FrameSync& sync) {
  if (frame.views.empty() || frame.views.size() > std::size_t(kMaxViews))
    return badInput("frame", "needs 1 or 2 views, got " + std::to_string(frame.views.size()));
  const Camera& c0 = frame.views.front();
  for (const Camera& c : frame.views)
    if (c.width != c0.width || c.height != c0.height || c.width <= 0 || c.height <= 0)
      return badInput("frame", "every view must have the same (positive) size");
  if (!outputs.empty() && outputs.size() != frame.views.size())
    return badInput("frame", "one external image per view, or none");
  for (const ExternalImage& o : outputs) {
    if (!isSupportedExternalFormat(o.format))
      return badInput("frame", "external image format " + std::to_string(int(o.format)) +
                                   " is not R8G8B8A8 or B8G8R8A8 (UNORM or SRGB)");
    if (o.width != c0.width || o.height != c0.height || o.image == VK_NULL_HANDLE)
      return badInput("frame", "an external image must have the views' size");
  }
  if (frame.miniature) {
    if (frame.kind != FrameKind::Thin) return badInput("frame", "a miniature needs a thin frame");
    if (!isSimilarity(frame.miniature->worldFromVolume))
      return badInput("frame",
                      "the miniature's worldFromVolume is not a similarity (rotation, "
                      "translation, uniform scale)");
  }
  if (frame.kind == FrameKind::Thin)
    CHECK_MSG(hasVolume() && shell_, "setVolume and setShell before a thin frame");
  else
    CHECK_MSG(hasVolume(), "setVolume before a classical frame");
  TV_TRY(ensureTarget(frame));
  if (frame.miniature) TV_TRY(ensureMiniatureLayers(frame));

  FrameStats stats;
  stats.reused = lastFrame_ && *lastFrame_ == frame && lastVolumeGeneration_ == volumeGeneration_ &&
                 lastShellGeneration_ == shellGeneration_;
  if (!stats.reused) {
    lastFrame_.reset();  // until this one is rendered
    haveImage_ = false;
    if (frame.kind == FrameKind::Thin)
      setThinUniforms(frame);
    else
      setClassicalUniforms(frame);
    if (frame.miniature) setMiniatureUniforms(frame);
  }
  stats.miniatureComposited = frame.miniature && miniatureScreen_.extent.width > 0;
  if (frame.miniature && miniatureArea_.extent.width > 0) {
    const VkRect2D& a = miniatureArea_;
    stats.miniatureArea = glm::ivec4(a.offset.x, a.offset.y, a.offset.x + int(a.extent.width),
                                     a.offset.y + int(a.extent.height));
  }
  if (stats.reused) {
    stats.gpuMs = 0.0;
    stats.paged = lastPaged_;
    stats.skippingPixels = lastSkipping_;
    if (outputs.empty() && sync.waitSemaphores.empty() && sync.signalSemaphores.empty() &&
        !sync.fence)
      return stats;  // nothing to submit at all
  }

  const bool multiview = frame.multiview && frame.views.size() > 1;
  Result<void> recorded;
  if (paged_ && !stats.reused) paged_->resetFeedback();
  if (volume_ && !stats.reused) resetFeedback(volume_->feedbackBuffer());
  submitter_->submit(
      frame.kind == FrameKind::Thin ? "thin frame" : "classical frame", sync,
      [&](VkCommandBuffer cmd) {
        if (!stats.reused) {
          if (queries_) {
            vkCmdResetQueryPool(cmd, queries_.get(), 0, 2);
            vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries_.get(), 0);
          }
          recorded = recordPasses(cmd, frame, multiview);
          {
            // The feedback counters, written by the passes, read by the host.
            VkMemoryBarrier b{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
            b.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
            b.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
            vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                                 VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &b, 0, nullptr, 0, nullptr);
          }
          if (queries_)
            vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_.get(), 1);
        }
        external_->record(cmd, *target_, outputs, stats.reused);
      });
  external_->releaseFrameObjects();
  TV_TRY(recorded);
  if (!stats.reused) {
    ++rendersIssued_;
    haveImage_ = true;
    readbackCurrent_ = false;
    stats.gpuMs = readTimestamps();
    lastGpuMs_ = stats.gpuMs;
    lastFrame_ = frame;
    lastVolumeGeneration_ = volumeGeneration_;
    lastShellGeneration_ = shellGeneration_;
    if (paged_) {
      const PagedVolumeStats ps = paged_->stats();
      const glm::u64vec2 fb = paged_->feedback();
      stats.paged = {ps.residentBricks, ps.slotsUsed, fb.x, fb.y, uploadedThisFrame_};
      stats.skippingPixels = fb.y;
    } else if (volume_) {
      stats.skippingPixels = readFeedback(volume_->feedbackBuffer()).y;
    }
    lastPaged_ = stats.paged;
    lastSkipping_ = stats.skippingPixels;
    uploadedThisFrame_ = 0;
  }
  return stats;
}

Result<void> Renderer::recordPasses(VkCommandBuffer cmd, const Frame& frame, bool multiview) {
  if (frame.kind == FrameKind::Classical)
    return classical_->record(cmd, *target_, shell_ ? &*shell_ : nullptr, multiview);
  if (!frame.miniature || miniatureScreen_.extent.width == 0) {
    // No miniature, or none of it on screen: the thin view straight into the target.
    thin_->record(cmd, *target_, *shell_, multiview);
    return {};
  }
  // The thin view and the miniature into their layers, then both into the target.
  thin_->record(cmd, *thinLayer_, *shell_, multiview);
  // Only the box's rectangle on screen (at least one pixel: the pass also
  // leaves the layer in the layout the composite's barrier expects).
  VkRect2D area = miniatureArea_;
  if (area.extent.width == 0) area = {{0, 0}, {1, 1}};
  TV_TRY(classical_->record(cmd, *miniLayer_, &*shell_, multiview, &area));
  composite_->record(cmd, *target_, *thinLayer_, *miniLayer_, multiview);
  return {};
}

Result<ImageRGBA> Renderer::readView(int view) {
  if (!target_ || !haveImage_) return badInput("readView", "no frame rendered yet");
  if (view < 0 || view >= target_->layers())
    return badInput("readView", "view " + std::to_string(view) + " of a " +
                                    std::to_string(target_->layers()) + "-view frame");
  if (!readbackCurrent_) {
    device_->submitOnce("readback", [&](VkCommandBuffer cmd) { target_->recordReadback(cmd); });
    readbackCurrent_ = true;
  }
  return target_->read(view);
}

}  // namespace thinvol::gpu
