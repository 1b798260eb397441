// The GPU renderer's front door: device, memory, the volume texture, the
// shell's buffers and the passes behind one object. The CLI, the desktop
// window and the XR app all drive this same object.
//
//   auto r = Renderer::create();           // Unsupported "no device" without Vulkan
//   r->setVolume(volume); r->setShell(shell);
//   ImageRGBA img = *r->renderThin(camera, params);   // premultiplied, like the CPU reference
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "renderer/ClassicalPass.hpp"
#include "renderer/Device.hpp"
#include "renderer/Instance.hpp"
#include "renderer/MemoryAllocator.hpp"
#include "renderer/OffscreenTarget.hpp"
#include "renderer/ShellGeometry.hpp"
#include "renderer/ThinPass.hpp"
#include "renderer/VolumeTexture.hpp"
#include "scene/Camera.hpp"
#include "scene/Image.hpp"
#include "scene/RenderParams.hpp"

namespace thinvol::gpu {

struct RendererOptions {
  InstanceOptions instance;
  DeviceOptions device;
  // See ThinPass::setHardwareTrilinear: off, the GPU equals the CPU reference.
  bool hardwareTrilinear = false;
  // Bricking limits of one volume texture piece (0: the device's); tests
  // lower them to force a split.
  VolumeTextureLimits volumeLimits;
};

struct GpuRenderStats {
  double gpuMs = -1.0;  // the pass between its timestamps; negative if unsupported
};

class Renderer {
 public:
  static Result<std::unique_ptr<Renderer>> create(const RendererOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads the volume (replacing the previous one), split into texture
  // pieces when it exceeds one texture's limits. Unsupported "volume too
  // large for the GPU: ..." when even the pieces do not fit.
  Result<void> setVolume(const Volume& volume);
  // Uploads the shell (after setVolume: curved positions are stored relative
  // to the volume centre).
  Result<void> setShell(const Shell& shell);
  // Partial re-uploads after an edit of the shell set with setShell.
  Result<void> updateShellVertices(const Shell& shell, std::uint32_t first, std::uint32_t count);
  Result<void> updateShellFaces(const Shell& shell, std::uint32_t firstFace,
                                std::uint32_t faceCount);

  // The thin view (paper Sect. 5.1) of the current volume and shell.
  Result<ImageRGBA> renderThin(const Camera& camera, const RenderParams& params,
                               GpuRenderStats* stats = nullptr);
  // The classical view (`--context`) of the current volume, with the shell's
  // M_curv drawn inside it when params.drawSurface (renderClassicalCpu's rules).
  Result<ImageRGBA> renderClassical(const Camera& camera, const RenderParams& params,
                                    GpuRenderStats* stats = nullptr);

  // Texture pieces the current volume is split into (1 unless bricked).
  int volumePieces() const { return volume_ ? volume_->pieceCount() : 0; }
  const Instance& instance() const { return *instance_; }
  const Device& device() const { return *device_; }
  std::string deviceName() const { return device_->properties().deviceName; }

 private:
  Renderer() = default;
  // Destruction runs bottom-up: GPU objects before the allocator, the
  // allocator before the device, the device before the instance.
  std::unique_ptr<Instance> instance_;
  std::unique_ptr<Device> device_;
  std::unique_ptr<MemoryAllocator> allocator_;
  std::unique_ptr<ThinPass> thin_;
  std::unique_ptr<ClassicalPass> classical_;
  std::optional<VolumeTexture> volume_;
  std::optional<ShellGeometry> shell_;
  std::optional<OffscreenTarget> target_;
  VolumeTextureLimits volumeLimits_;

  Result<void> ensureTarget(const Camera& camera);

  // The volume's physical space, kept from setVolume.
  glm::ivec3 dims_{0};
  glm::dvec3 origin_{0.0}, centre_{0.0};
  glm::dmat3 indexFromPhysical_{1.0};
  double minSpacing_ = 1.0;
  double boxRadius_ = 0.0;      // the volume box lies within this distance of its centre
  FrameTolerances tolerances_;  // the shell's, for the per-fragment frame
};

}  // namespace thinvol::gpu
