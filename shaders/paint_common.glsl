// Shared by the painter's fragment shaders (spliced after the #version line; see
// core/paint/painter.cpp). Paper lookups and the Blinn–Phong model of spec strokes.md §12.

// Paper height (R channel of a tileable texture) at canvas position p (canvas units, y up).
float paperHeight(sampler2D paper, vec2 p, float repeats) {
  return texture(paper, p * repeats).r;
}

// Paper normal by forward differences: step = one difference step in canvas units, slope =
// height scale / step (so the relief does not depend on the canvas or paper resolution).
vec3 paperNormal(sampler2D paper, vec2 p, float repeats, float step, float heightScale) {
  float h = paperHeight(paper, p, repeats);
  float hx = paperHeight(paper, p + vec2(step, 0.0), repeats);
  float hy = paperHeight(paper, p + vec2(0.0, step), repeats);
  return normalize(vec3(-(hx - h) * heightScale / step, -(hy - h) * heightScale / step, 1.0));
}

// sRGB transfer functions, per channel (IEC 61966-2-1).
vec3 srgbToLinear(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), c));
}
vec3 linearToSrgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
