#version 450 core
// Shows a texture upright: Plume uploads an Image's top row to t = 0 (gpu/gl_objects.h), so
// the rectangle's top edge (vUv.y = 1) samples t = 0.
uniform sampler2D uTexture;
in vec2 vUv;
layout(location = 0) out vec4 fragColor;

void main() {
  fragColor = texture(uTexture, vec2(vUv.x, 1.0 - vUv.y));
}
