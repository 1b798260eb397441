// C_p on the GPU: the interpolated vertex bases re-orthonormalised (n first,
// then x, y = n × x), with the fallbacks of spec §2 (interpolateFrame in
// scene/src/Frames.cpp). Shared by the thin pass and the bench's frame probe,
// so that the stress test measures the code the thin pass runs.
//
// The includer defines, before including this file,
//   vec3 foldFaceNormal();  // the curved face's normal (zero if degenerate)
// which is only read when the interpolated normal vanishes (a sharp fold).

vec3 anyPerpendicular(vec3 n) {
  vec3 axis = abs(n.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
  return normalize(axis - dot(axis, n) * n);
}

// x, y, n: the barycentric interpolation of the vertex frames' columns; n0:
// the provoking vertex's normal; tol: (zeroNormal, parallelTangent).
mat3 interpolatedFrameOf(vec3 x, vec3 y, vec3 n, vec3 n0, vec2 tol) {
  vec3 fn;
  float ln = length(n);
  if (ln > tol.x) {
    fn = n / ln;
  } else {
    // Normals of a sharp fold cancel: the curved triangle's own normal.
    vec3 f = foldFaceNormal();
    float lf = length(f);
    fn = lf > 0.0 ? f / lf : n0;
  }
  vec3 xp = x - dot(x, fn) * fn;
  float lx = length(xp);
  vec3 fx;
  if (lx > tol.y) {
    fx = xp / lx;
  } else {
    vec3 yp = y - dot(y, fn) * fn;
    float ly = length(yp);
    fx = ly > tol.y ? normalize(cross(yp / ly, fn)) : anyPerpendicular(fn);
  }
  return mat3(fx, cross(fn, fx), fn);
}
