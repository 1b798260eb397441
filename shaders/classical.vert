#version 450
// Classical pass, subpass 1: one full-screen triangle; every pixel casts its
// own ray in the fragment stage, exactly as Camera::pixelRay.
void main() {
  vec2 p = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}
