#version 450 core
// The painter's last pass (core/paint/painter.h): lights the oil relief (spec strokes.md §12,
// with the negative dot products clamped) or the paper ground (§13.1), darkens charcoal
// overlaps, and composites strokes over undercoat over paper over background, all linear
// premultiplied RGBA. The painter splices `#define STYLE n` in (0 oil, 1 pencil, 2 charcoal), so
// each style compiles only its own code.
in vec2 vUv;  // (0,0) bottom-left … (1,1) top-right of the canvas
uniform sampler2D uColor;        // stroke colour buffer, premultiplied
uniform sampler2D uAux;          // oil: (count/256, Σ brush alpha, -, top height); charcoal: (deposit sum)
uniform sampler2D uUndercoat;    // premultiplied linear, Image rows (top row at t = 0)
uniform sampler2D uPaper;
uniform int uHasUndercoat;
uniform vec4 uBackground;        // premultiplied linear
uniform float uUndercoatOpacity;
uniform float uPaperOpacity;     // 0 where the style has no paper ground
uniform vec3 uCombine;           // (top factor, additive factor, additive log factor)
uniform float uTexStep;          // oil: difference step in texture units
uniform float uHeightScale;
uniform vec3 uLight;
uniform float uVz;
uniform float uGlossiness;
uniform vec3 uMaterial;          // (kd, ks, ka)
uniform float uIntensity;
uniform float uCanvasScale;
uniform int uReliefNeutral;      // oil: a flat canvas shows the colour (PaintSettings::reliefNeutral)
uniform vec2 uCanvasUnits;       // canvas size in canvas units (W/M, H/M)
uniform vec3 uPaper3;            // (repeats, step in canvas units, height scale)
uniform float uDarkening;        // charcoal
layout(location = 0) out vec4 fragColor;

// (diffuse n·L, specular) of the Blinn–Phong model at NDC position ndc, both ≥ 0.
vec2 blinnPhong(vec3 n, vec2 ndc) {
  vec3 pos = vec3(uCanvasScale * ndc, 0.0);
  vec3 v = normalize(vec3(0.0, 0.0, uVz) - pos);
  vec3 l = normalize(uLight - pos);
  vec3 h = normalize(v + l);
  float g = uGlossiness;
  float norm = (g + 2.0) * (g + 0.4) / (8.0 * 3.14159265 * (exp2(-g / 2.0) + g));
  float nl = max(dot(n, l), 0.0);
  return vec2(nl, nl * norm * pow(max(dot(n, h), 0.0), g));
}

float combinedHeight(vec4 aux) {
  return aux.a * uCombine.x + uCombine.y * log(1.0 + uCombine.z * 256.0 * aux.r);
}

vec4 over(vec4 top, vec4 bottom) { return top + (1.0 - top.a) * bottom; }

void main() {
  vec2 ndc = vUv * 2.0 - 1.0;
  vec4 ground = uBackground;
#if STYLE == 1 || STYLE == 2
  if (uPaperOpacity > 0.0) {
    vec3 n = paperNormal(uPaper, vUv * uCanvasUnits, uPaper3.x, uPaper3.y, uPaper3.z);
    vec2 light = blinnPhong(n, ndc);
    float lit = clamp(uMaterial.z + uIntensity * (uMaterial.x * light.x + uMaterial.y * light.y), 0.0, 1.0);
    ground = over(vec4(vec3(lit), 1.0) * uPaperOpacity, ground);
  }
#endif
  vec4 under = ground;
  if (uHasUndercoat != 0)
    under = over(texture(uUndercoat, vec2(vUv.x, 1.0 - vUv.y)) * uUndercoatOpacity, ground);

  vec4 c = texture(uColor, vUv);
#if STYLE == 0
  if (c.a > 0.0) {
    vec4 aux = texture(uAux, vUv);
    float mask = aux.r > 0.0 ? 1.0 : 0.0;
    float h = combinedHeight(aux) * uHeightScale;
    float hx = combinedHeight(texture(uAux, vUv + vec2(uTexStep, 0.0))) * uHeightScale;
    float hy = combinedHeight(texture(uAux, vUv + vec2(0.0, uTexStep))) * uHeightScale;
    vec3 n = normalize(vec3(-(hx - h) / uTexStep, -(hy - h) / uTexStep, 1.0));
    vec2 light = blinnPhong(n, ndc);
    // The relief is lit on the display-encoded colour, as the released renderer lights its 8-bit
    // colours (its ka, kd, ks are tuned there): lit in linear light, the specular term lifts dark
    // paint several times over (deep blue turns purple-grey).
    vec3 shown = linearToSrgb(c.rgb / c.a);
    vec3 lit = uMaterial.z * shown + mask * uIntensity * (uMaterial.x * light.x * shown + uMaterial.y * light.y);
    if (uReliefNeutral != 0) {
      // Minus what a flat canvas would get here: the relief modulates the colour around itself.
      vec2 even = blinnPhong(vec3(0.0, 0.0, 1.0), ndc);
      vec3 flatLit = uMaterial.z * shown + mask * uIntensity * (uMaterial.x * even.x * shown + uMaterial.y * even.y);
      lit += shown - flatLit;
    }
    c = vec4(srgbToLinear(clamp(lit, 0.0, 1.0)) * c.a, c.a);
  }
#elif STYLE == 2
  {
    float layers = texture(uAux, vUv).r;
    c.rgb *= 1.0 - uDarkening * (1.0 - exp(-0.7 * max(layers - 1.0, 0.0)));  // saturating build-up
  }
#endif
#if STYLE == 0
  // Oil: the undercoat fills the gaps between strokes only. Under a stroke's brush (aux.g, the
  // summed brush alpha) what its colour's own alpha lets through is the ground, so a stroke carrying
  // the transferred colour and alpha shows that colour over the ground, not over a second copy.
  float covered = clamp(max(texture(uAux, vUv).g, c.a), 0.0, 1.0);
  fragColor = c + (1.0 - covered) * under + (covered - c.a) * ground;
#else
  // Pencil and charcoal: the undercoat is a wash on the paper, under the drawing's grain.
  fragColor = over(c, under);
#endif
}
