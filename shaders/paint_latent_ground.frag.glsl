#version 450 core
// Transparent style, ground pass (core/paint/painter.h): writes the latent canvas the strokes
// are mixed into — the undercoat's premultiplied latents (bilinear: mixing is linear in the
// latent space) over the background's. Two targets: (c0, c1, c2, α)·α-premultiplied and
// (residual, α).
in vec2 vUv;
uniform sampler2D uUnder0;
uniform sampler2D uUnder1;
uniform int uHasUndercoat;
uniform float uUndercoatOpacity;
uniform vec4 uBackground0;
uniform vec4 uBackground1;
layout(location = 0) out vec4 outLatent0;
layout(location = 1) out vec4 outLatent1;

void main() {
  vec4 g0 = uBackground0, g1 = uBackground1;
  if (uHasUndercoat != 0) {
    vec2 t = vec2(vUv.x, 1.0 - vUv.y);
    vec4 u0 = texture(uUnder0, t) * uUndercoatOpacity;
    vec4 u1 = texture(uUnder1, t) * uUndercoatOpacity;
    g0 = u0 + (1.0 - u1.a) * g0;
    g1 = u1 + (1.0 - u1.a) * g1;
  }
  outLatent0 = g0;
  outLatent1 = g1;
}
