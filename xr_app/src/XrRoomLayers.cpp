#include "XrRoomLayers.hpp"

#include <algorithm>
#include <cmath>

#include "interaction/Pointer.hpp"

namespace thinvol::app {

namespace {

constexpr int kFloorPixels = 512;
constexpr double kFloorMetres = 4.0;

XrPosef toXr(const EyePose& p) {
  XrPosef x;
  x.orientation = {float(p.orientation.x), float(p.orientation.y), float(p.orientation.z),
                   float(p.orientation.w)};
  x.position = {float(p.position.x), float(p.position.y), float(p.position.z)};
  return x;
}

}  // namespace

XrQuadLayer::XrQuadLayer(const XrProgram& program, int width, int height)
    : swapchain_(program, 1, width, height) {}

void XrQuadLayer::setImage(XrEyeUpload& upload, const ImageRGBA& image) {
  CHECK(image.width == swapchain_.width() && image.height == swapchain_.height());
  VkImage target = swapchain_.acquire(0);
  upload.upload(image, target, swapchain_.format());
  swapchain_.release(0);
  hasImage_ = true;
}

XrCompositionLayerBaseHeader* XrQuadLayer::layer(XrSpace space, const EyePose& pose,
                                                 glm::dvec2 size) {
  quad_ = {XR_TYPE_COMPOSITION_LAYER_QUAD};
  quad_.layerFlags = XR_COMPOSITION_LAYER_BLEND_TEXTURE_SOURCE_ALPHA_BIT;
  quad_.space = space;
  quad_.eyeVisibility = XR_EYE_VISIBILITY_BOTH;
  quad_.subImage.swapchain = swapchain_.handle(0);
  quad_.subImage.imageRect = {{0, 0}, {swapchain_.width(), swapchain_.height()}};
  quad_.pose = toXr(pose);
  quad_.size = {float(size.x), float(size.y)};
  return reinterpret_cast<XrCompositionLayerBaseHeader*>(&quad_);
}

ImageRGBA floorGridImage(int pixels, double metres) {
  ImageRGBA img(pixels, pixels);
  const double perLine = pixels * 0.25 / metres;  // pixels between lines
  for (int y = 0; y < pixels; ++y)
    for (int x = 0; x < pixels; ++x) {
      const double fx = std::fmod(x + 0.5, perLine), fy = std::fmod(y + 0.5, perLine);
      const bool line = fx < 1.5 || fy < 1.5;
      const bool metre =
          std::fmod(x + 0.5, 4 * perLine) < 1.5 || std::fmod(y + 0.5, 4 * perLine) < 1.5;
      const float a = metre ? 0.6f : line ? 0.3f : 0.0f;
      img.at(x, y) = glm::vec4(0.6f * a, 0.7f * a, 0.8f * a, a);  // premultiplied grey-blue
    }
  return img;
}

XrRoomLayers::XrRoomLayers(const XrProgram& program)
    : program_(program), floor_(program, kFloorPixels, kFloorPixels), laser_(program, 8, 128) {}

MiniaturePlacement miniaturePlacement(const glm::dvec3& boxLo, const glm::dvec3& boxHi,
                                      const glm::dmat4& T_local_flat, const glm::dvec3& flatLo,
                                      const glm::dvec3& flatHi, double floorY) {
  const glm::dvec3 extent = boxHi - boxLo;
  const double largest = std::max({extent.x, extent.y, extent.z, 1e-9});
  const double s = kMiniatureSize / largest;  // m per mm
  // Volume x -> LOCAL +x, y -> LOCAL -z, z -> LOCAL +y (up): a rotation.
  const glm::dmat3 R(glm::dvec3(1, 0, 0), glm::dvec3(0, 0, -1), glm::dvec3(0, 1, 0));
  const glm::dvec3 midFlat(0.5 * (flatLo + flatHi));
  const glm::dvec3 edge(T_local_flat * glm::dvec4(flatHi.x, midFlat.y, 0.0, 1.0));
  const glm::dvec3 panelCentre(T_local_flat * glm::dvec4(midFlat.x, midFlat.y, 0.0, 1.0));
  const glm::dvec3 centre(edge.x + kMiniatureRight, panelCentre.y - kMiniatureDrop, edge.z);
  const glm::dvec3 boxCentre = 0.5 * (boxLo + boxHi);
  MiniaturePlacement p;
  glm::dmat4 T(R * s);
  T[3] = glm::dvec4(centre - R * (s * boxCentre), 1.0);
  p.T_local_volume = T;
  // The box's bottom (LOCAL y) and the floor, in volume z.
  const double bottomY = centre.y - 0.5 * s * extent.z;
  const double floorZ = boxLo.z - (bottomY - floorY) / s;
  const double topZ = boxLo.z - kPedestalGap / s;
  // A box less than the gap above the floor (or below it) stands on none:
  // a pedestal from the floor up to its top would be upside down.
  if (floorZ >= topZ) return p;
  const glm::dvec3 inset = 0.1 * extent;
  p.pedestal = Box{glm::dvec3(boxLo.x + inset.x, boxLo.y + inset.y, floorZ),
                   glm::dvec3(boxHi.x - inset.x, boxHi.y - inset.y, topZ)};
  return p;
}

ImageRGBA laserImage(int width, int height) {
  ImageRGBA img(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double across = 1.0 - std::abs((x + 0.5) / width * 2.0 - 1.0);  // 1 at the core
      const double along = 1.0 - 0.7 * (y + 0.5) / height;  // row 0 at the controller
      const float a = float(across * along * 0.9);
      img.at(x, y) = glm::vec4(a, a * 0.35f, a * 0.3f, a);  // premultiplied red-white
    }
  return img;
}

void XrRoomLayers::appendLaser(XrEyeUpload& upload, const XrHandPose& rightAim,
                               const glm::dmat4& T_local_flat, const glm::dvec3& headLocal,
                               std::vector<XrCompositionLayerBaseHeader*>& layers) {
  if (!rightAim.valid) return;
  if (!laser_.hasImage()) laser_.setImage(upload, laserImage(8, 128));
  const glm::dvec3 o = rightAim.pose.position;
  const glm::dvec3 d = glm::normalize(rightAim.pose.orientation * glm::dvec3(0, 0, -1));
  // The panel's plane: M_flat's z = 0; the hit back in LOCAL.
  double length = 2.0;
  if (const auto hit =
          interaction::hitPlaneZ0(interaction::pointerFromPose(glm::inverse(T_local_flat), o, d)))
    length = std::min(glm::length(glm::dvec3(T_local_flat * glm::dvec4(*hit, 1.0)) - o), 10.0);
  // The quad's y along the ray (row 0 of the image at the controller, the
  // top of a quad is +y), z towards the head, x = y × z.
  const glm::dvec3 y = -d;
  glm::dvec3 z = headLocal - (o + 0.5 * length * d);
  z -= y * glm::dot(z, y);
  if (glm::length(z) < 1e-9) z = glm::abs(y.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
  z = glm::normalize(z - y * glm::dot(z, y));
  const glm::dvec3 x = glm::cross(y, z);
  EyePose p;
  p.position = o + 0.5 * length * d;
  p.orientation = glm::quat_cast(glm::dmat3(x, y, z));
  layers.push_back(laser_.layer(program_.localSpace(), p, {0.004, length}));
}

PanelOverlayPlace panelOverlayPlace(const glm::dmat4& T_local_flat, const glm::dvec3& flatLo,
                                    const glm::dvec3& flatHi) {
  const glm::dmat3 M(T_local_flat);
  const double scale = glm::length(M[0]);  // m per mm
  PanelOverlayPlace p;
  if (!(scale > 0.0)) return p;
  const glm::dvec3 mid = 0.5 * (flatLo + flatHi);
  p.pose.position = glm::dvec3(T_local_flat * glm::dvec4(mid.x, mid.y, 0.0, 1.0));
  p.pose.orientation = glm::normalize(glm::quat_cast(M / scale));
  p.size = scale * glm::dvec2(flatHi.x - flatLo.x, flatHi.y - flatLo.y);
  return p;
}

void XrRoomLayers::setPanelLabels(XrEyeUpload& upload, const ImageRGBA& image) {
  panelLabelsShown_ = image.width > 0 && image.height > 0;
  if (!panelLabelsShown_) return;
  if (!panelLabels_)
    panelLabels_ = std::make_unique<XrQuadLayer>(program_, image.width, image.height);
  panelLabels_->setImage(upload, image);
}

void XrRoomLayers::appendPanelLabels(const glm::dmat4& T_local_flat, const glm::dvec3& flatLo,
                                     const glm::dvec3& flatHi,
                                     std::vector<XrCompositionLayerBaseHeader*>& layers) {
  if (!panelLabelsShown_ || !panelLabels_) return;
  const PanelOverlayPlace p = panelOverlayPlace(T_local_flat, flatLo, flatHi);
  if (p.size.x > 0.0 && p.size.y > 0.0)
    layers.push_back(panelLabels_->layer(program_.localSpace(), p.pose, p.size));
}

void XrRoomLayers::uploadFloor(XrEyeUpload& upload) {
  if (floorUploaded_) return;
  floor_.setImage(upload, floorGridImage(kFloorPixels, kFloorMetres));
  floorUploaded_ = true;
}

void XrRoomLayers::append(std::vector<XrCompositionLayerBaseHeader*>& layers) {
  // The floor: STAGE's y = 0, else 1.6 m below LOCAL's origin; under the
  // panel's default place. A quad lies in its xy-plane: rotate it flat.
  if (floor_.hasImage()) {
    const bool stage = program_.stageSpace() != XR_NULL_HANDLE;
    EyePose p;
    p.position = {0.0, stage ? 0.0 : -1.6, -1.2};
    p.orientation = glm::angleAxis(-0.5 * glm::pi<double>(), glm::dvec3(1, 0, 0));
    layers.push_back(floor_.layer(stage ? program_.stageSpace() : program_.localSpace(), p,
                                  {kFloorMetres, kFloorMetres}));
  }
}

}  // namespace thinvol::app
