#version 450
// Copy into an external image (an XR swapchain or window image): one layer
// of the renderer's RGBA32F target, premultiplied, composited over black
// (alpha 1). Our values are display values: for an _SRGB attachment they
// are decoded here so the hardware's encode on write stores round(255 v),
// the byte a PNG of the frame holds.
layout(constant_id = 0) const bool kDecodeSrgb = false;

layout(set = 0, binding = 0) uniform sampler2DArray source;
// The source layer (the push constant of views.glsl's layout).
layout(push_constant) uniform ViewSelect { int firstView; } VS;

layout(location = 0) out vec4 outColor;

vec3 srgbToLinear(vec3 v) {
  return mix(v / 12.92, pow((v + 0.055) / 1.055, vec3(2.4)), greaterThan(v, vec3(0.04045)));
}

void main() {
  vec4 c = texelFetch(source, ivec3(gl_FragCoord.xy, VS.firstView), 0);
  vec3 rgb = clamp(c.rgb, 0.0, 1.0);  // premultiplied: already over black
  outColor = vec4(kDecodeSrgb ? srgbToLinear(rgb) : rgb, 1.0);
}
