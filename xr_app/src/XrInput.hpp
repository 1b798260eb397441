// The OpenXR action system for spec §5's controller mapping: one action set,
// poses for both hands (right aim = brush pointer, right grip = panel grab,
// left grip = the tablet), trigger, squeeze, thumbstick and the two tool
// buttons on the right hand, suggested for every profile of the binding
// table (XrBindings).
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "XrBindings.hpp"
#include "XrEyeCamera.hpp"
#include "XrProgram.hpp"

namespace thinvol::app {

struct XrHandPose {
  bool valid = false;  // position and orientation both valid
  EyePose pose;        // in LOCAL
};

struct XrInputState {
  XrHandPose rightAim, rightGrip, leftAim, leftGrip;
  float trigger = 0.0f;  // 0..1
  float squeeze = 0.0f;  // 0..1
  glm::vec2 thumbstick{0.0f};
  bool nextTool = false, previousTool = false;  // pressed since the last sync
  // Layer steps since the last sync (the left hand: +1 deeper, -1 shallower
  // per press or thumbstick flick).
  int layerStep = 0;
};

// A thumbstick axis as a detent: a flick past kFlickOn is one step of its
// sign; the next needs the stick back inside kFlickOff first.
class StickFlick {
 public:
  static constexpr float kFlickOn = 0.7f, kFlickOff = 0.3f;
  int update(float value);

 private:
  bool armed_ = true;
};

class XrInput {
 public:
  // After the session exists (the action set is attached to it). Profiles
  // the runtime refuses are skipped with a warning unless quiet.
  XrInput(const XrProgram& program, const XrBindingTable& bindings, bool quiet);
  ~XrInput();
  XrInput(const XrInput&) = delete;
  XrInput& operator=(const XrInput&) = delete;

  // xrSyncActions (only while focused: the runtime gives no input otherwise)
  // and the state at `time` (poses located in LOCAL).
  XrInputState sync(XrTime time, bool focused);
  const std::vector<std::string>& suggestedProfiles() const { return profiles_; }

 private:
  XrAction action(const std::string& name) const;
  XrHandPose locate(XrSpace space, XrTime time) const;

  const XrProgram& program_;
  XrActionSet set_ = XR_NULL_HANDLE;
  XrPath right_ = XR_NULL_PATH, left_ = XR_NULL_PATH;
  std::vector<std::pair<std::string, XrAction>> actions_;
  XrSpace rightAim_ = XR_NULL_HANDLE, rightGrip_ = XR_NULL_HANDLE;
  XrSpace leftAim_ = XR_NULL_HANDLE, leftGrip_ = XR_NULL_HANDLE;
  std::vector<std::string> profiles_;
  StickFlick layerFlick_;
};

}  // namespace thinvol::app
