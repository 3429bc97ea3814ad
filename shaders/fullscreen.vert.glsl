#version 450 core
// A screen-aligned rectangle from gl_VertexID alone (no attributes): draw 4 vertices as a
// GL_TRIANGLE_STRIP. uRect = (xmin, ymin, xmax, ymax) in normalised device coordinates.
// vUv runs from (0,0) at the rectangle's bottom-left to (1,1) at its top-right.
uniform vec4 uRect;
out vec2 vUv;

void main() {
  vec2 corner = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1));
  vUv = corner;
  gl_Position = vec4(mix(uRect.xy, uRect.zw, corner), 0.0, 1.0);
}
