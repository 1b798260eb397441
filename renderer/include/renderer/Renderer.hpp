// The GPU renderer's front door: device, memory, the volume texture, the
// shell's buffers and the passes behind one object. The CLI, the desktop
// window and the XR app all drive this same object.
//
//   auto r = Renderer::create();           // Unsupported "no device" without Vulkan
//   r->setVolume(volume); r->setShell(shell);
//   ImageRGBA img = *r->renderThin(camera, params);   // premultiplied, like the CPU reference
//
// A frame is a list of views (1, or 2 for a stereo pair) of the thin or the
// classical view; both eyes go in one multiview pass (or one pass per view,
// Frame::multiview = false, kept for comparison):
//
//   Frame f{FrameKind::Thin, {left, right}, params};
//   FrameStats st = *r->renderFrame(f);            // into the renderer's RGBA32F target
//   ImageRGBA l = *r->readView(0), rr = *r->readView(1);
//   ExternalImage eyes[2] = {{img, VK_FORMAT_R8G8B8A8_SRGB, w, h, 0},   // XR: a 2-layer
//                            {img, VK_FORMAT_R8G8B8A8_SRGB, w, h, 1}};  // swapchain image
//   r->renderFrame(f, eyes);                       // + a FrameSync for a window's semaphores
//
// A thin frame may carry a world-in-miniature (Frame::miniature): the
// classical view of the volume, placed in the frame's world by a
// similarity, drawn depth-correctly with the panel (a composite pass orders
// the panel, the volume box, a pedestal and the box's outline per pixel):
//
//   f.miniature = Miniature{T_world_volume, classicalParams, pedestalBox};
//
// A frame whose inputs (views, params, multiview, the volume and shell as
// last set or updated) equal the last one's is not rendered again
// (FrameStats::reused; rendersIssued() does not move); its image is reused,
// also for the external images, which are written every frame.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "renderer/ClassicalPass.hpp"
#include "renderer/Device.hpp"
#include "renderer/ExternalTarget.hpp"
#include "renderer/Instance.hpp"
#include "renderer/MemoryAllocator.hpp"
#include "renderer/OffscreenTarget.hpp"
#include "renderer/PagedVolume.hpp"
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
  // A paged volume's brick pool (setPagedVolume; `--gpu-memory`), 0: half
  // the device-local budget; and the voxel bytes uploadBricks takes between
  // two frames (the coarsest level's bricks do not count).
  VkDeviceSize gpuMemory = 0;
  VkDeviceSize uploadBytesPerFrame = VkDeviceSize(64) << 20;
  // Off: no timestamp queries, gpuMs stays -1, as on a device without them
  // (a driver whose timestamps are unreliable; bench --no-gpu-timestamps).
  bool timestamps = true;
};

// A paged volume's counters of one frame (all 0 for a volume set whole).
struct PagedFrameStats {
  std::uint64_t residentBricks = 0;  // mapped bricks of every level (slots + uniform)
  std::uint64_t poolSlotsUsed = 0;   // non-uniform resident bricks
  std::uint64_t fallbackPixels = 0;  // pixels with a sample drawn from a coarser level
  std::uint64_t skippingPixels = 0;  // pixels whose march skipped empty bricks
  std::uint64_t bytesUploaded = 0;   // voxel bytes uploaded since the previous frame
};

struct GpuRenderStats {
  double gpuMs = -1.0;  // the frame's passes between timestamps (a reused frame: the last
                        // render's); negative if unsupported
  PagedFrameStats paged;
  // Pixels whose march skipped empty bricks (either volume kind; a reused
  // frame: the last render's). Zero with skipping off, and the image the same.
  std::uint64_t skippingPixels = 0;
};

class CompositePass;
class ExternalTargetPass;
struct MarchUniforms;
class FrameSubmitter;

enum class FrameKind { Thin, Classical };

// A world-in-miniature of a thin frame: the classical view of the volume
// (with M_curv, its overlay and the crop box as the params say) placed in
// the frame's world, on an optional pedestal, with the box's edges drawn.
// Per pixel the panel (M_flat's plane z = 0, where the thin view drew
// something), the (cropped) volume box's entry, the pedestal and the
// outline are ordered by distance along the pixel's ray and composited
// front to back: exact for disjoint convex pieces (the panel's slab, the
// box, the pedestal), approximate where the panel is pushed into the box.
struct Miniature {
  // Volume physical coordinates (mm) -> the frame's world (the views' frame:
  // M_flat's, mm, for a thin frame). A similarity: rotation, translation,
  // uniform scale (BadInput otherwise).
  glm::dmat4 worldFromVolume{1.0};
  // The classical view's (mode, TF, crop, drawSurface, wireframe). Both
  // passes share the volume's one pre-integration table: a pre-integrated
  // miniature whose table would differ from a pre-integrated thin view's is
  // marched without pre-integration.
  RenderParams params;
  std::optional<Box> pedestal =
      std::nullopt;     // an opaque box in volume coordinates, drawn lit grey
  bool outline = true;  // the edges of the (crop) box, thin lines
  bool operator==(const Miniature&) const = default;
};

// Is T a similarity without reflection (orthogonal columns of one length
// > 0, positive determinant, relative tolerance 1e-6; last row 0 0 0 1
// within 1e-9)?
bool isSimilarity(const glm::dmat4& T);

// The pedestal's colour (opaque) on a face of unit outward normal n (volume
// coordinates): Lambert, a fixed light, grey * (ambient + (1 - ambient) *
// max(0, n . light)).
glm::dvec3 pedestalColor(const glm::dvec3& normal);
// The outline's colour (premultiplied, opaque): pixels whose centre's ray
// enters the (crop) box within 0.75 px of an edge of the face it enters.
inline const glm::vec4 kMiniatureOutlineColor{0.35f, 0.75f, 1.0f, 1.0f};

struct Frame {
  FrameKind kind = FrameKind::Thin;
  // 1 or 2 views (a stereo pair: left, right), all of the same size; each
  // a perspective (symmetric, or asymmetric as OpenXR's XrFovf) or
  // orthographic Camera, i.e. a pose and a projection.
  std::vector<Camera> views;
  RenderParams params;
  // Two views: both in one render pass with VK_KHR_multiview (true), or one
  // render pass per view (false; the comparison path).
  bool multiview = true;
  // Thin frames only (BadInput for a classical frame).
  std::optional<Miniature> miniature = std::nullopt;
  bool operator==(const Frame&) const = default;
};

struct FrameStats {
  bool reused = false;  // unchanged inputs: nothing rendered, the last image kept
  // GPU time of the passes of every view (timestamps before the first and
  // after the last; not the readback or the copies into external images);
  // 0 when reused, negative without timestamps. Multiview vs two-pass: the
  // same frame with multiview true / false.
  double gpuMs = -1.0;
  // A frame with a miniature: the pixels its classical pass wrote (x0, y0,
  // x1, y1, x1 and y1 excluded; all 0 when none is on screen): the bounds
  // of the (cropped) volume box on screen, one pixel wider, over the views.
  glm::ivec4 miniatureArea{0};
  // A frame with a miniature that is on screen: the thin view, the
  // miniature and the composite were drawn. Off screen in every view (the
  // box, the crop box's outline, the pedestal): false, the thin frame alone.
  bool miniatureComposited = false;
  PagedFrameStats paged;  // a reused frame: the last render's
  std::uint64_t skippingPixels = 0;  // as GpuRenderStats::skippingPixels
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
  // A paged volume instead (replacing the current one): the levels'
  // geometry, a pool of desc.poolBytes (0: RendererOptions::gpuMemory) and
  // empty page tables; bricks come with uploadBricks. Level 0 is the
  // volume the views see (its physical space, as setVolume's).
  Result<void> setPagedVolume(const PagedVolumeDesc& desc);
  // Uploads bricks in order while this frame's upload budget lasts and a
  // slot is free or evictable (PagedVolume::upload); the caller hands the
  // rest in again after the next frame. Upload the coarsest level first.
  Result<BrickUploadResult> uploadBricks(std::span<const BrickUpload> bricks);
  // Marks resident bricks as used (LRU), e.g. those in the current views.
  void touchBricks(std::span<const BrickId> ids);
  // The pool size a paged volume gets at most: RendererOptions::gpuMemory,
  // or half the device-local budget.
  VkDeviceSize pagedMemoryLimit() const;
  // The paged volume (null unless setPagedVolume).
  const PagedVolume* pagedVolume() const { return paged_ ? &*paged_ : nullptr; }
  // Uploads the shell (after setVolume: curved positions are stored relative
  // to the volume centre).
  Result<void> setShell(const Shell& shell);
  // Partial re-uploads after an edit of the shell set with setShell.
  Result<void> updateShellVertices(const Shell& shell, std::uint32_t first, std::uint32_t count);
  Result<void> updateShellFaces(const Shell& shell, std::uint32_t firstFace,
                                std::uint32_t faceCount);

  // The thin view (paper Sect. 5.1) of the current volume and shell: a
  // one-view frame, read back.
  Result<ImageRGBA> renderThin(const Camera& camera, const RenderParams& params,
                               GpuRenderStats* stats = nullptr);
  // The classical view (`--context`) of the current volume, with the shell's
  // M_curv drawn inside it when params.drawSurface (renderClassicalCpu's
  // rules), its overlay colours and, with params.wireframe, its edges.
  Result<ImageRGBA> renderClassical(const Camera& camera, const RenderParams& params,
                                    GpuRenderStats* stats = nullptr);

  // Renders the frame's views into the renderer's own target (or reuses the
  // last frame's image when nothing changed), and with outputs (one per
  // view, empty: none) writes view i into outputs[i] in the same
  // submission, with sync's semaphores and fence. Waits for the GPU.
  // BadInput for a frame without views, with more than two, of mixed sizes,
  // or an output of another size or an unsupported format.
  Result<FrameStats> renderFrame(const Frame& frame, std::span<const ExternalImage> outputs = {},
                                 const FrameSync& sync = {});
  // View i of the last frame rendered (or reused), read back.
  Result<ImageRGBA> readView(int view);
  // Every view of the frame, rendered (or reused) and read back.
  Result<std::vector<ImageRGBA>> renderViews(const Frame& frame, FrameStats* stats = nullptr);

  // Frames actually rendered since creation (reused frames do not count).
  std::uint64_t rendersIssued() const { return rendersIssued_; }
  // Forgets the last frame, so the next one is rendered whatever it is
  // (benchmarks timing the same frame again).
  void invalidate() { lastFrame_.reset(); }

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
  std::optional<PagedVolume> paged_;
  VkDeviceSize gpuMemory_ = 0, uploadBytesPerFrame_ = 0;
  VkDeviceSize uploadedThisFrame_ = 0;
  PagedFrameStats lastPaged_;
  std::uint64_t lastSkipping_ = 0;
  std::optional<ShellGeometry> shell_;
  std::optional<OffscreenTarget> target_;
  std::unique_ptr<ExternalTargetPass> external_;
  // A thin frame with a miniature: the thin view and the miniature are
  // rendered into these (per size, made on first use), the composite pass
  // (made by the first frame with a miniature) writes target_ from them.
  std::unique_ptr<CompositePass> composite_;
  std::optional<OffscreenTarget> thinLayer_, miniLayer_;
  std::unique_ptr<FrameSubmitter> submitter_;
  DeviceHandle<VkQueryPool> queries_;
  VolumeTextureLimits volumeLimits_;

  // The unchanged-frame test: the last frame and the data generations it saw.
  std::optional<Frame> lastFrame_;
  std::uint64_t volumeGeneration_ = 0, shellGeneration_ = 0;
  std::uint64_t lastVolumeGeneration_ = 0, lastShellGeneration_ = 0;
  std::uint64_t rendersIssued_ = 0;
  double lastGpuMs_ = -1.0;
  bool haveImage_ = false;        // the target holds a rendered frame (readView works)
  bool readbackCurrent_ = false;  // the host buffer holds the target's current image

  bool hasVolume() const { return volume_ || paged_; }
  VolumeBinding volumeBinding() const { return paged_ ? paged_->binding() : volume_->binding(); }
  float valueScale() const { return paged_ ? paged_->valueScale() : volume_->valueScale(); }
  void prepareVolume(const RenderParams& p, MarchUniforms& u);
  // The volume's physical space (level 0's for a paged one).
  void setVolumeSpace(const SourceLevel& level);
  void bindVolume();
  Result<void> ensureTarget(const Frame& frame);
  Result<void> ensureMiniatureLayers(const Frame& frame);
  void setThinUniforms(const Frame& frame);
  void setClassicalUniforms(const Frame& frame);
  // The miniature's classical uniforms (views in volume coordinates) and the
  // composite's.
  void setMiniatureUniforms(const Frame& frame);
  // The pixels the miniature's classical pass writes (empty: none on screen)
  // and those where the composite meets any piece of the miniature (the
  // box, the outline, the pedestal; empty: the thin frame alone is drawn).
  void setMiniatureAreas(const Frame& frame);
  VkRect2D miniatureArea_{}, miniatureScreen_{};
  Result<void> recordPasses(VkCommandBuffer cmd, const Frame& frame, bool multiview);
  double readTimestamps() const;

  // The volume's physical space, kept from setVolume.
  glm::ivec3 dims_{0};
  glm::dvec3 origin_{0.0}, centre_{0.0};
  glm::dmat3 indexFromPhysical_{1.0};
  double minSpacing_ = 1.0;
  double boxRadius_ = 0.0;      // the volume box lies within this distance of its centre
  FrameTolerances tolerances_;  // the shell's, for the per-fragment frame
};

}  // namespace thinvol::gpu
