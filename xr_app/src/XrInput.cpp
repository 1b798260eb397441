#include "XrInput.hpp"

#include <cstdio>
#include <cstring>

#include "XrCheck.hpp"

namespace thinvol::app {

namespace {

XrPath toPath(XrInstance instance, const std::string& s) {
  XrPath p = XR_NULL_PATH;
  CHECK_XR(xrStringToPath(instance, s.c_str(), &p));
  return p;
}

}  // namespace

int StickFlick::update(float value) {
  const float a = value < 0.0f ? -value : value;
  if (!armed_) {
    if (a < kFlickOff) armed_ = true;
    return 0;
  }
  if (a <= kFlickOn) return 0;
  armed_ = false;
  return value > 0.0f ? +1 : -1;
}

XrInput::XrInput(const XrProgram& program, const XrBindingTable& bindings, bool quiet)
    : program_(program) {
  XrInstance inst = program.instance();
  XrActionSetCreateInfo si{XR_TYPE_ACTION_SET_CREATE_INFO};
  std::strcpy(si.actionSetName, "thinvol");
  std::strcpy(si.localizedActionSetName, "thinvol");
  CHECK_XR(xrCreateActionSet(inst, &si, &set_));
  right_ = toPath(inst, "/user/hand/right");
  left_ = toPath(inst, "/user/hand/left");

  struct Spec {
    const char* name;
    const char* label;
    XrActionType type;
    int hands;  // 0: right, 1: left, 2: both
  };
  const Spec specs[] = {
      {"aim_pose", "Brush pointer", XR_ACTION_TYPE_POSE_INPUT, 2},
      {"grip_pose", "Grip", XR_ACTION_TYPE_POSE_INPUT, 2},
      {"trigger", "Brush pressure", XR_ACTION_TYPE_FLOAT_INPUT, 0},
      {"squeeze", "Grab the panel", XR_ACTION_TYPE_FLOAT_INPUT, 0},
      {"thumbstick", "Brush strength and size", XR_ACTION_TYPE_VECTOR2F_INPUT, 0},
      {"next_tool", "Next tool", XR_ACTION_TYPE_BOOLEAN_INPUT, 0},
      {"previous_tool", "Previous tool", XR_ACTION_TYPE_BOOLEAN_INPUT, 0},
      {"layer_deeper", "Layer deeper", XR_ACTION_TYPE_BOOLEAN_INPUT, 1},
      {"layer_shallower", "Layer shallower", XR_ACTION_TYPE_BOOLEAN_INPUT, 1},
      {"layer_stick", "Layer step (flick)", XR_ACTION_TYPE_VECTOR2F_INPUT, 1},
  };
  for (const Spec& s : specs) {
    XrActionCreateInfo ai{XR_TYPE_ACTION_CREATE_INFO};
    std::strcpy(ai.actionName, s.name);
    std::strcpy(ai.localizedActionName, s.label);
    ai.actionType = s.type;
    XrPath hands[2] = {right_, left_};
    ai.countSubactionPaths = s.hands == 2 ? 2 : 1;
    ai.subactionPaths = s.hands == 1 ? hands + 1 : hands;
    XrAction a = XR_NULL_HANDLE;
    CHECK_XR(xrCreateAction(set_, &ai, &a));
    actions_.emplace_back(s.name, a);
  }

  for (const auto& [profile, map] : bindings) {
    std::vector<XrActionSuggestedBinding> suggested;
    for (const auto& [name, paths] : map)
      for (const auto& p : paths) {
        XrPath path = XR_NULL_PATH;
        if (XR_FAILED(xrStringToPath(inst, p.c_str(), &path))) continue;
        suggested.push_back({action(name), path});
      }
    if (suggested.empty()) continue;
    XrInteractionProfileSuggestedBinding b{XR_TYPE_INTERACTION_PROFILE_SUGGESTED_BINDING};
    b.interactionProfile = toPath(inst, profile);
    b.countSuggestedBindings = std::uint32_t(suggested.size());
    b.suggestedBindings = suggested.data();
    XrResult r = xrSuggestInteractionProfileBindings(inst, &b);
    if (XR_SUCCEEDED(r)) {
      profiles_.push_back(profile);
    } else if (r == XR_ERROR_PATH_UNSUPPORTED || r == XR_ERROR_PATH_INVALID) {
      if (!quiet)
        std::fprintf(stderr, "warning: xr: the runtime refused the bindings of %s (%s)\n",
                     profile.c_str(), std::string(xrResultName(r)).c_str());
    } else {
      CHECK_XR(r);
    }
  }

  auto space = [&](const char* name, XrPath hand) {
    XrActionSpaceCreateInfo ci{XR_TYPE_ACTION_SPACE_CREATE_INFO};
    ci.action = action(name);
    ci.subactionPath = hand;
    ci.poseInActionSpace.orientation.w = 1.0f;
    XrSpace s = XR_NULL_HANDLE;
    CHECK_XR(xrCreateActionSpace(program.session(), &ci, &s));
    return s;
  };
  rightAim_ = space("aim_pose", right_);
  rightGrip_ = space("grip_pose", right_);
  leftAim_ = space("aim_pose", left_);
  leftGrip_ = space("grip_pose", left_);

  XrSessionActionSetsAttachInfo attach{XR_TYPE_SESSION_ACTION_SETS_ATTACH_INFO};
  attach.countActionSets = 1;
  attach.actionSets = &set_;
  CHECK_XR(xrAttachSessionActionSets(program.session(), &attach));
}

XrInput::~XrInput() {
  for (XrSpace s : {rightAim_, rightGrip_, leftAim_, leftGrip_})
    if (s) xrDestroySpace(s);
  if (set_) xrDestroyActionSet(set_);  // destroys its actions
}

XrAction XrInput::action(const std::string& name) const {
  for (const auto& [n, a] : actions_)
    if (n == name) return a;
  CHECK_MSG(false, "unknown action " + name);
  return XR_NULL_HANDLE;
}

XrHandPose XrInput::locate(XrSpace space, XrTime time) const {
  XrSpaceLocation loc{XR_TYPE_SPACE_LOCATION};
  CHECK_XR(xrLocateSpace(space, program_.localSpace(), time, &loc));
  XrHandPose h;
  const XrSpaceLocationFlags need =
      XR_SPACE_LOCATION_POSITION_VALID_BIT | XR_SPACE_LOCATION_ORIENTATION_VALID_BIT;
  h.valid = (loc.locationFlags & need) == need;
  const auto& p = loc.pose;
  h.pose.position = {p.position.x, p.position.y, p.position.z};
  h.pose.orientation =
      glm::dquat(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
  return h;
}

XrInputState XrInput::sync(XrTime time, bool focused) {
  XrInputState s;
  if (!focused) return s;
  XrActiveActionSet active{set_, XR_NULL_PATH};
  XrActionsSyncInfo sync{XR_TYPE_ACTIONS_SYNC_INFO};
  sync.countActiveActionSets = 1;
  sync.activeActionSets = &active;
  XrResult r = xrSyncActions(program_.session(), &sync);
  if (r == XR_SESSION_NOT_FOCUSED) return s;
  CHECK_XR(r);

  XrActionStateGetInfo get{XR_TYPE_ACTION_STATE_GET_INFO};
  get.subactionPath = right_;
  auto floatOf = [&](const char* name) {
    get.action = action(name);
    XrActionStateFloat f{XR_TYPE_ACTION_STATE_FLOAT};
    CHECK_XR(xrGetActionStateFloat(program_.session(), &get, &f));
    return f.isActive ? f.currentState : 0.0f;
  };
  auto pressed = [&](const char* name) {
    get.action = action(name);
    XrActionStateBoolean b{XR_TYPE_ACTION_STATE_BOOLEAN};
    CHECK_XR(xrGetActionStateBoolean(program_.session(), &get, &b));
    return b.isActive && b.changedSinceLastSync && b.currentState;
  };
  s.trigger = floatOf("trigger");
  s.squeeze = floatOf("squeeze");
  get.action = action("thumbstick");
  XrActionStateVector2f v{XR_TYPE_ACTION_STATE_VECTOR2F};
  CHECK_XR(xrGetActionStateVector2f(program_.session(), &get, &v));
  if (v.isActive) s.thumbstick = {v.currentState.x, v.currentState.y};
  s.nextTool = pressed("next_tool");
  s.previousTool = pressed("previous_tool");
  get.subactionPath = left_;
  s.layerStep = (pressed("layer_deeper") ? 1 : 0) - (pressed("layer_shallower") ? 1 : 0);
  get.action = action("layer_stick");
  XrActionStateVector2f stick{XR_TYPE_ACTION_STATE_VECTOR2F};
  CHECK_XR(xrGetActionStateVector2f(program_.session(), &get, &stick));
  s.layerStep += layerFlick_.update(stick.isActive ? stick.currentState.y : 0.0f);
  s.rightAim = locate(rightAim_, time);
  s.rightGrip = locate(rightGrip_, time);
  s.leftAim = locate(leftAim_, time);
  s.leftGrip = locate(leftGrip_, time);
  return s;
}

}  // namespace thinvol::app
