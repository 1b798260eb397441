// Trilinear sampling of the volume in continuous index space (voxel centres
// at integer indices), in data units, clamped to the edge voxels: the rules
// of Volume::sampleIndex and Volume::gradientPhysical.
layout(set = 0, binding = 1) uniform sampler3D volumeTex;

// True for formats without linear filtering: interpolate eight texels here.
layout(constant_id = 0) const bool kShaderTrilinear = false;

float sampleIndex(vec3 idx) {
  if (kShaderTrilinear) {
    ivec3 d = ivec3(P.dims.xyz);
    idx = clamp(idx, vec3(0.0), vec3(d - 1));
    ivec3 i0 = min(ivec3(floor(idx)), d - 1);
    ivec3 i1 = min(i0 + 1, d - 1);
    vec3 f = idx - vec3(i0);
    float c000 = texelFetch(volumeTex, i0, 0).r;
    float c100 = texelFetch(volumeTex, ivec3(i1.x, i0.y, i0.z), 0).r;
    float c010 = texelFetch(volumeTex, ivec3(i0.x, i1.y, i0.z), 0).r;
    float c110 = texelFetch(volumeTex, ivec3(i1.x, i1.y, i0.z), 0).r;
    float c001 = texelFetch(volumeTex, ivec3(i0.x, i0.y, i1.z), 0).r;
    float c101 = texelFetch(volumeTex, ivec3(i1.x, i0.y, i1.z), 0).r;
    float c011 = texelFetch(volumeTex, ivec3(i0.x, i1.y, i1.z), 0).r;
    float c111 = texelFetch(volumeTex, i1, 0).r;
    float c00 = mix(c000, c100, f.x), c10 = mix(c010, c110, f.x);
    float c01 = mix(c001, c101, f.x), c11 = mix(c011, c111, f.x);
    return mix(mix(c00, c10, f.y), mix(c01, c11, f.y), f.z) * P.dims.w;
  }
  // Texel centres at (i + 0.5) / dim; clamp-to-edge = the CPU's clamp.
  return texture(volumeTex, (idx + 0.5) / P.dims.xyz).r * P.dims.w;
}

// Central differences half a voxel either side along each index axis, then
// the chain rule to physical axes (value / mm).
vec3 gradientPhysical(vec3 idx) {
  vec3 g;
  g.x = sampleIndex(idx + vec3(0.5, 0.0, 0.0)) - sampleIndex(idx - vec3(0.5, 0.0, 0.0));
  g.y = sampleIndex(idx + vec3(0.0, 0.5, 0.0)) - sampleIndex(idx - vec3(0.0, 0.5, 0.0));
  g.z = sampleIndex(idx + vec3(0.0, 0.0, 0.5)) - sampleIndex(idx - vec3(0.0, 0.0, 0.5));
  return mat3(P.gradientToPhysical) * g;
}
