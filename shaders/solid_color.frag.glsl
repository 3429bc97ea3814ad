#version 450 core
// One colour everywhere (straight, not premultiplied, alpha).
uniform vec4 uColor;
layout(location = 0) out vec4 fragColor;

void main() {
  fragColor = uColor;
}
