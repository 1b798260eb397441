#include "renderer/PagedVolume.hpp"

#include <algorithm>
#include <cstddef>
#include <cmath>
#include <cstring>
#include <string>

#include "MarchUniforms.hpp"
#include "renderer/Device.hpp"
#include "renderer/VolumeTexture.hpp"
#include "renderer/VulkanCheck.hpp"
#include "scene/Check.hpp"

namespace thinvol::gpu {

namespace {

// shaders/paged_sampling.glsl's PagedLevel and the PageTable block's fixed
// part (std430: vec4-sized members only).
struct PagedLevelGpu {
  glm::vec4 fromLevel0[3];
  glm::vec4 offset;
  glm::ivec4 dims;  // w: first entry
  glm::ivec4 grid;
};
struct PageTableHeader {
  glm::ivec4 info;       // levels, B, B + 2
  glm::ivec4 poolSlots;  // slots per axis
  PagedLevelGpu levels[PagedVolume::kMaxLevels];
};
static_assert(sizeof(PageTableHeader) == 32 + PagedVolume::kMaxLevels * 96);
static_assert(sizeof(PageTableHeader) <= VolumeTexture::kNoPageTableBytes);

glm::dmat3 indexToPhysical(const SourceLevel& l) {
  return l.direction * glm::dmat3(glm::dvec3(l.spacing.x, 0, 0), glm::dvec3(0, l.spacing.y, 0),
                                  glm::dvec3(0, 0, l.spacing.z));
}

void transition(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                VkAccessFlags srcAccess, VkAccessFlags dstAccess, VkPipelineStageFlags srcStage,
                VkPipelineStageFlags dstStage) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  b.oldLayout = from;
  b.newLayout = to;
  b.srcAccessMask = srcAccess;
  b.dstAccessMask = dstAccess;
  vkCmdPipelineBarrier(cmd, srcStage, dstStage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

}  // namespace

Result<PagedVolume> PagedVolume::create(const Device& device, MemoryAllocator& allocator,
                                        const PagedVolumeDesc& desc, VkDeviceSize poolBytes) {
  const int nl = int(desc.levels.size());
  if (nl < 1 || nl > kMaxLevels)
    return badInput("paged volume", "needs 1 to " + std::to_string(kMaxLevels) + " levels, got " +
                                        std::to_string(nl));
  if (desc.brickSize < 2) return badInput("paged volume", "the brick size must be at least 2");
  for (const SourceLevel& l : desc.levels)
    if (glm::any(glm::lessThan(l.dims, glm::ivec3(1))))
      return badInput("paged volume", "a level has no voxels");
  PagedVolume pv;
  pv.desc_ = desc;
  const int B = desc.brickSize, S = B + 2;
  const VkFormat format = volumeTextureFormat(desc.type, pv.valueScale_);
  const VkDeviceSize slotBytes = VkDeviceSize(S) * S * S * bytesPerVoxel(desc.type);

  // The page table: a header (levels, pool layout), then every level's
  // entries; the ranges alike, without the header.
  PageTableHeader header{};
  std::uint64_t entries = 0;
  const SourceLevel& l0 = desc.levels[0];
  const glm::dmat3 m0 = indexToPhysical(l0);
  for (int l = 0; l < nl; ++l) {
    const SourceLevel& L = desc.levels[std::size_t(l)];
    const glm::ivec3 g = (L.dims + B - 1) / B;
    pv.grids_.push_back(g);
    pv.firstEntry_.push_back(entries);
    // Level-0 index -> physical -> this level's index.
    const glm::dmat3 inv = glm::inverse(indexToPhysical(L));
    const glm::dmat3 a = inv * m0;
    const glm::dvec3 o = inv * (l0.origin - L.origin);
    PagedLevelGpu& h = header.levels[l];
    for (int c = 0; c < 3; ++c) h.fromLevel0[c] = glm::vec4(glm::vec3(a[c]), 0.0f);
    h.offset = glm::vec4(glm::vec3(o), 0.0f);
    h.dims = glm::ivec4(L.dims, int(entries));
    h.grid = glm::ivec4(g, 0);
    entries += std::uint64_t(g.x) * g.y * g.z;
  }
  if (entries >= std::uint64_t(kConstant))
    return badInput("paged volume", "too many bricks for one page table");

  // The pool: as many slots as poolBytes holds, within the image limit.
  const std::uint32_t maxDim = device.properties().limits.maxImageDimension3D;
  const std::uint64_t perAxis = std::max<std::uint64_t>(1, maxDim / std::uint32_t(S));
  const std::uint64_t want = poolBytes / slotBytes;
  if (want < 1)
    return Error{ErrorCode::Unsupported, "gpu",
                 "the brick pool of " + std::to_string(poolBytes) + " bytes holds no brick of " +
                     std::to_string(slotBytes) + " bytes"};
  // The grid of at most `want` slots that holds the most (most pools get
  // exactly the slots they pay for).
  glm::ivec3 n(1);
  std::uint64_t best = 0;
  for (std::uint64_t x = 1; x <= std::min(want, perAxis) && best < want; ++x)
    for (std::uint64_t y = 1; y <= std::min(want / x, perAxis) && best < want; ++y) {
      const std::uint64_t z = std::min(want / (x * y), perAxis);
      if (x * y * z > best) {
        best = x * y * z;
        n = glm::ivec3(int(x), int(y), int(z));
      }
    }
  pv.poolSlots_ = n;
  header.info = glm::ivec4(nl, B, S, 0);
  header.poolSlots = glm::ivec4(n, 0);
  const std::uint32_t slots = std::uint32_t(n.x) * std::uint32_t(n.y) * std::uint32_t(n.z);

  VkFormatProperties fp;
  vkGetPhysicalDeviceFormatProperties(device.physical(), format, &fp);
  // Float pools are filtered in the shader: their bricks may hold NaN, whose
  // sample must be NaN (missing) as on the CPU (VolumeTexture's rule, for
  // data whose voxels are not all known up front).
  pv.hardwareFilter_ =
      (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT) &&
      desc.type != VoxelType::F32;
  VkImageCreateInfo info =
      imageInfo(VK_IMAGE_TYPE_3D, format,
                {std::uint32_t(n.x * S), std::uint32_t(n.y * S), std::uint32_t(n.z * S)},
                VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT);
  auto img = GpuImage::create(device, allocator, info, VK_IMAGE_VIEW_TYPE_3D, "brick pool");
  if (!img) return img.error();
  pv.pool_ = std::move(*img);
  device.submitOnce("brick pool layout", [&](VkCommandBuffer cmd) {
    transition(cmd, pv.pool_.handle(), VK_IMAGE_LAYOUT_UNDEFINED,
               VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, 0, VK_ACCESS_SHADER_READ_BIT,
               VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT);
  });

  pv.entries_.assign(entries, kAbsent);
  pv.rangesCpu_.assign(entries, glm::vec2(0.0f));
  const VkBufferUsageFlags usage =
      VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  auto pt = Buffer::create(device, allocator, sizeof(header) + entries * sizeof(std::uint32_t),
                           usage, MemoryUsage::DeviceLocal, "page table");
  if (!pt) return pt.error();
  pv.pageTable_ = std::move(*pt);
  TV_TRY(pv.pageTable_.write(device, allocator, 0, &header, sizeof(header)));
  TV_TRY(pv.pageTable_.write(device, allocator, sizeof(header), pv.entries_.data(),
                             entries * sizeof(std::uint32_t)));
  auto rg = Buffer::create(device, allocator, entries * sizeof(glm::vec2), usage,
                           MemoryUsage::DeviceLocal, "brick pool ranges");
  if (!rg) return rg.error();
  pv.ranges_ = std::move(*rg);
  TV_TRY(pv.ranges_.write(device, allocator, 0, pv.rangesCpu_.data(), entries * sizeof(glm::vec2)));
  auto fb = createFeedbackBuffer(device, allocator, "page feedback");
  if (!fb) return fb.error();
  pv.feedback_ = std::move(*fb);
  auto table = createPreintegrationBuffer(device, allocator);
  if (!table) return table.error();
  pv.table_ = std::move(*table);

  pv.sampler_ = createVolumeSampler(device, pv.hardwareFilter_, "brick pool sampler");

  pv.slotEntry_.assign(slots, kFree);
  pv.slotPinned_.assign(slots, false);
  pv.slotStamp_.assign(slots, 0);
  pv.lruPos_.resize(slots);
  pv.inLru_.assign(slots, false);
  for (std::uint32_t i = slots; i > 0; --i) pv.freeSlots_.push_back(i - 1);
  pv.stats_.slotCount = slots;
  pv.levelResident_.assign(std::size_t(nl), 0);
  pv.levelFlag_.assign(std::size_t(nl), 0);
  return pv;
}

std::size_t PagedVolume::levelOfEntry(std::uint64_t e) const {
  return std::size_t(std::upper_bound(firstEntry_.begin(), firstEntry_.end(), e) -
                     firstEntry_.begin()) -
         1;
}

Result<void> PagedVolume::writeLevelFlags(const Device& device, MemoryAllocator& allocator) {
  // The shader skips levels with nothing resident (no page-table read there).
  for (std::size_t l = 0; l < levelResident_.size(); ++l) {
    const std::int32_t any = levelResident_[l] > 0 ? 1 : 0;
    if (any == levelFlag_[l]) continue;
    levelFlag_[l] = any;
    const VkDeviceSize at = offsetof(PageTableHeader, levels) + l * sizeof(PagedLevelGpu) +
                            offsetof(PagedLevelGpu, grid) + 3 * sizeof(std::int32_t);
    TV_TRY(pageTable_.write(device, allocator, at, &any, sizeof(any)));
  }
  return {};
}

std::uint64_t PagedVolume::entryIndex(const BrickId& id) const {
  const glm::ivec3 g = grids_[std::size_t(id.level)];
  const glm::ivec3 b = id.brick;
  return firstEntry_[std::size_t(id.level)] +
         (std::uint64_t(b.z) * std::uint64_t(g.y) + std::uint64_t(b.y)) * std::uint64_t(g.x) +
         std::uint64_t(b.x);
}

bool PagedVolume::resident(const BrickId& id) const {
  return entries_[entryIndex(id)] != kAbsent;
}

void PagedVolume::releaseSlot(std::uint32_t slot) {
  if (inLru_[slot]) lru_.erase(lruPos_[slot]);
  inLru_[slot] = false;
  slotEntry_[slot] = kFree;
  slotPinned_[slot] = false;
  freeSlots_.push_back(slot);
  --stats_.slotsUsed;
}

Result<BrickUploadResult> PagedVolume::upload(const Device& device, MemoryAllocator& allocator,
                                              std::span<const BrickUpload> bricks,
                                              VkDeviceSize budget) {
  const int S = slotSize();
  const std::size_t slotBytes = std::size_t(S) * S * S * bytesPerVoxel(desc_.type);
  const int coarsest = int(desc_.levels.size()) - 1;
  ++stamp_;
  BrickUploadResult r;
  std::vector<std::uint64_t> dirty;                                  // entries changed
  std::vector<std::pair<const BrickUpload*, std::uint32_t>> copies;  // brick -> slot
  for (const BrickUpload& b : bricks) {
    const BrickId& id = b.id;
    if (id.level < 0 || id.level > coarsest || glm::any(glm::lessThan(id.brick, glm::ivec3(0))) ||
        glm::any(glm::greaterThanEqual(id.brick, grids_[std::size_t(std::max(0, id.level))])))
      return badInput("uploadBricks", "brick outside its level");
    if (!b.uniform && b.voxels.size() != slotBytes)
      return badInput("uploadBricks", "a brick needs " + std::to_string(slotBytes) +
                                          " bytes of voxels, got " +
                                          std::to_string(b.voxels.size()));
    const bool pinned = id.level == coarsest;
    const std::uint64_t e = entryIndex(id);
    const std::uint32_t old = entries_[e];
    const bool hasSlot = old != kAbsent && old != kConstant;
    if (old == kAbsent) ++levelResident_[std::size_t(id.level)];
    if (b.uniform) {
      if (hasSlot) releaseSlot(old);
      if (old == kAbsent) ++stats_.residentBricks;
      entries_[e] = kConstant;
      rangesCpu_[e] = glm::vec2(float(b.value));
    } else {
      if (!pinned && r.bytes + slotBytes > budget) break;
      std::uint32_t slot = 0;
      if (hasSlot) {
        slot = old;
      } else if (!freeSlots_.empty()) {
        slot = freeSlots_.back();
        freeSlots_.pop_back();
        ++stats_.slotsUsed;
      } else {
        // The least recently used slot not written by this call.
        if (lru_.empty() || slotStamp_[lru_.back()] == stamp_) break;
        slot = lru_.back();
        const std::uint64_t victim = slotEntry_[slot];
        entries_[victim] = kAbsent;
        --levelResident_[levelOfEntry(victim)];
        dirty.push_back(victim);
        --stats_.residentBricks;
        ++stats_.evictions;
        ++r.evicted;
        lru_.pop_back();
        inLru_[slot] = false;
      }
      if (old == kAbsent || old == kConstant) {
        if (old == kAbsent) ++stats_.residentBricks;
      }
      slotEntry_[slot] = e;
      slotPinned_[slot] = pinned;
      slotStamp_[slot] = stamp_;
      if (inLru_[slot]) lru_.erase(lruPos_[slot]);
      inLru_[slot] = !pinned;
      if (!pinned) lruPos_[slot] = lru_.insert(lru_.begin(), slot);
      entries_[e] = slot;
      rangesCpu_[e] = glm::vec2(float(b.minValue), float(b.maxValue));
      copies.emplace_back(&b, slot);
      r.bytes += slotBytes;
    }
    dirty.push_back(e);
    ++r.accepted;
  }
  if (dirty.empty()) return r;
  TV_TRY(writeLevelFlags(device, allocator));

  // One staging buffer: the voxels, then the changed entries and ranges in
  // runs of consecutive indices.
  std::sort(dirty.begin(), dirty.end());
  dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  std::vector<std::pair<std::uint64_t, std::uint64_t>> runs;  // [first, last]
  for (std::uint64_t e : dirty)
    if (!runs.empty() && runs.back().second + 1 == e)
      runs.back().second = e;
    else
      runs.emplace_back(e, e);
  const VkDeviceSize voxelBytes = VkDeviceSize(copies.size()) * slotBytes;
  const VkDeviceSize entryBytes = dirty.size() * sizeof(std::uint32_t);
  const VkDeviceSize rangeOffset = (voxelBytes + entryBytes + 7) / 8 * 8;
  const VkDeviceSize total = rangeOffset + dirty.size() * sizeof(glm::vec2);
  auto staging = Buffer::create(device, allocator, total, VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                                MemoryUsage::Upload, "brick staging");
  if (!staging) return staging.error();
  std::byte* dst = staging->mapped();
  std::vector<VkBufferImageCopy> regions;
  for (std::size_t i = 0; i < copies.size(); ++i) {
    std::memcpy(dst + i * slotBytes, copies[i].first->voxels.data(), slotBytes);
    const std::uint32_t s = copies[i].second;
    const glm::ivec3 at =
        glm::ivec3(int(s % std::uint32_t(poolSlots_.x)),
                   int(s / std::uint32_t(poolSlots_.x) % std::uint32_t(poolSlots_.y)),
                   int(s / std::uint32_t(poolSlots_.x * poolSlots_.y))) *
        S;
    VkBufferImageCopy region{};
    region.bufferOffset = i * slotBytes;
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageOffset = {at.x, at.y, at.z};
    region.imageExtent = {std::uint32_t(S), std::uint32_t(S), std::uint32_t(S)};
    regions.push_back(region);
  }
  std::vector<VkBufferCopy> entryCopies, rangeCopies;
  VkDeviceSize k = 0;
  for (auto [first, last] : runs) {
    const VkDeviceSize n = last - first + 1;
    std::memcpy(dst + voxelBytes + k * sizeof(std::uint32_t), &entries_[first],
                n * sizeof(std::uint32_t));
    std::memcpy(dst + rangeOffset + k * sizeof(glm::vec2), &rangesCpu_[first],
                n * sizeof(glm::vec2));
    entryCopies.push_back({voxelBytes + k * sizeof(std::uint32_t),
                           sizeof(PageTableHeader) + first * sizeof(std::uint32_t),
                           n * sizeof(std::uint32_t)});
    rangeCopies.push_back(
        {rangeOffset + k * sizeof(glm::vec2), first * sizeof(glm::vec2), n * sizeof(glm::vec2)});
    k += n;
  }
  device.submitOnce("brick upload", [&](VkCommandBuffer cmd) {
    if (!regions.empty()) {
      transition(cmd, pool_.handle(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_ACCESS_SHADER_READ_BIT,
                 VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                 VK_PIPELINE_STAGE_TRANSFER_BIT);
      vkCmdCopyBufferToImage(cmd, staging->handle(), pool_.handle(),
                             VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, std::uint32_t(regions.size()),
                             regions.data());
      transition(cmd, pool_.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                 VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_ACCESS_TRANSFER_WRITE_BIT,
                 VK_ACCESS_SHADER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                 VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT);
    }
    // Earlier frames' reads of the tables before these writes, the writes
    // before the next frame's reads.
    VkMemoryBarrier before{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    before.srcAccessMask = VK_ACCESS_SHADER_READ_BIT;
    before.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                         0, 1, &before, 0, nullptr, 0, nullptr);
    vkCmdCopyBuffer(cmd, staging->handle(), pageTable_.handle(), std::uint32_t(entryCopies.size()),
                    entryCopies.data());
    vkCmdCopyBuffer(cmd, staging->handle(), ranges_.handle(), std::uint32_t(rangeCopies.size()),
                    rangeCopies.data());
    VkMemoryBarrier after{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    after.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    after.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                         0, 1, &after, 0, nullptr, 0, nullptr);
  });
  stats_.bytesUploaded += r.bytes;
  return r;
}

void PagedVolume::touch(std::span<const BrickId> ids) {
  for (const BrickId& id : ids) {
    const std::uint32_t e = entries_[entryIndex(id)];
    if (e == kAbsent || e == kConstant || !inLru_[e]) continue;
    lru_.splice(lru_.begin(), lru_, lruPos_[e]);
  }
}

PagedVolumeStats PagedVolume::stats() const {
  return stats_;
}

VolumeBinding PagedVolume::binding() const {
  VolumeBinding b;
  for (auto& i : b.images)
    i = {sampler_.get(), pool_.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  b.bricks = {ranges_.handle(), 0, ranges_.size()};
  b.table = {table_.handle(), 0, table_.size()};
  b.pageTable = {pageTable_.handle(), 0, pageTable_.size()};
  b.feedback = {feedback_.handle(), 0, feedback_.size()};
  b.hardwareFilter = hardwareFilter_;
  b.paged = true;
  return b;
}

void PagedVolume::prepare(const RenderParams& p, double minSpacing, MarchUniforms& u) {
  prepareMarch(p, minSpacing, true, table_, tableCpu_, u);
  u.bricks = glm::ivec4(grids_[0], desc_.brickSize);
  u.pieceGrid = glm::ivec4(1, 1, 1, 1);
  u.pieceCells = glm::ivec4(1);
}

void PagedVolume::resetFeedback() {
  thinvol::gpu::resetFeedback(feedback_);
}

glm::u64vec2 PagedVolume::feedback() const {
  return readFeedback(feedback_);
}

}  // namespace thinvol::gpu
