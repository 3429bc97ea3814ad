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
