#version 450 core
// Transparent style, decode pass (core/paint/painter.h): the latent canvas — premultiplied
// pigment concentrations (c0, c1, c2, α) and (residual, α), ground and strokes "over"-blended,
// which is linear mixing in the latent space — back to linear premultiplied RGBA.
// pigmentDecode() is spliced in from plume::paint::PigmentModel::glslDecode().
in vec2 vUv;
uniform sampler2D uLatent0;
uniform sampler2D uLatent1;
layout(location = 0) out vec4 fragColor;

void main() {
  vec4 l0 = texture(uLatent0, vUv);
  vec4 l1 = texture(uLatent1, vUv);
  float a = l1.a;
  if (a <= 1e-6) {
    fragColor = vec4(0.0);
    return;
  }
  vec4 c = vec4(l0.xyz, a - l0.x - l0.y - l0.z) / a;
  vec3 rgb = clamp(pigmentDecode(c, l1.rgb / a), 0.0, 1.0);
  fragColor = vec4(rgb * min(a, 1.0), min(a, 1.0));
}
