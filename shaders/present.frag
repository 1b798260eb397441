#version 450
// Copy into an external image (an XR swapchain or window image): one layer
// of the renderer's RGBA32F target, premultiplied, composited over black
// (alpha 1). Our values are display values v: an _UNORM attachment stores
// round(255 v) itself. An _SRGB attachment's encode on write would treat
// them as linear, so the byte q = round(255 v) is chosen here and a linear
// value that the encode rounds back to exactly q is written.
layout(constant_id = 0) const bool kDecodeSrgb = false;

layout(set = 0, binding = 0) uniform sampler2DArray source;
// The source layer (the push constant of views.glsl's layout).
layout(push_constant) uniform ViewSelect { int firstView; } VS;

layout(location = 0) out vec4 outColor;

// The sRGB decode (IEC 61966-2-1) of c = q / 255, q = 0..255: the linear
// segment below 0.04045, above it a degree-5 polynomial fitted to
// ((c + 0.055) / 1.055)^2.4 in relative error (scripts/fit_srgb_decode.py):
// its encode lands within 0.06 of a step of q for every q, where 0.5 would
// change the byte. pow() cost llvmpipe three quarters of the pass.
vec3 linearOfBytes(vec3 c) {
  vec3 p = vec3(0.104237624);
  p = p * c + vec3(-0.340888888);
  p = p * c + vec3(0.689157546);
  p = p * c + vec3(0.513814569);
  p = p * c + vec3(0.0332411155);
  p = p * c + vec3(0.000905103108);
  return mix(c / 12.92, p, greaterThan(c, vec3(0.04045)));
}

void main() {
  vec4 c = texelFetch(source, ivec3(gl_FragCoord.xy, VS.firstView), 0);
  vec3 rgb = clamp(c.rgb, 0.0, 1.0);  // premultiplied: already over black
  if (kDecodeSrgb) rgb = linearOfBytes(floor(rgb * 255.0 + 0.5) / 255.0);
  outColor = vec4(rgb, 1.0);
}
