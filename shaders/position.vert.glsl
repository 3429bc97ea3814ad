#version 450 core
// 2D geometry already in normalised device coordinates.
layout(location = 0) in vec2 aPosition;

void main() {
  gl_Position = vec4(aPosition, 0.0, 1.0);
}
