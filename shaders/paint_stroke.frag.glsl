#version 450 core
// Stroke fragments of every paint style (core/paint/painter.h); outputs are premultiplied. The
// painter splices `#define STYLE n` in, so each style compiles only its own branch (llvmpipe runs
// every side of a uniform-dependent branch under a mask, texture fetches included).
//   0 oil:         colour = colour × brush; aux = (1/256 count, Σ brush, 1/256 count, topmost height)
//   1 pencil:      alpha × (f + tan θ)/f, θ between the stroke tangent and the paper normal, clamped
//   2 charcoal:    soft stick pressure thresholded by the paper tooth + smudge; aux = deposit sum
//   (oil: aux.g = Σ brush alpha, where the finish pass hides the undercoat)
//   3 transparent: (α·c0, α·c1, α·c2, α) and (α·residual, α), "over"-blended pigment latents
in vec2 vUv;
in vec4 vColor;
flat in vec2 vTile;
in vec2 vTangent;
in vec4 vPigment;
uniform sampler2D uBrush;        // colour/alpha atlas
uniform sampler2D uBrushHeight;  // oil height atlas (R = height, A = where it applies)
uniform sampler2D uPaper;        // paper height, repeat wrap
uniform vec2 uAtlas;             // (variants, length levels)
uniform float uPixelsPerUnit;    // M
uniform vec3 uPaper3;            // (repeats, difference step in canvas units, height scale)
uniform float uPencilFactor;
uniform vec3 uCharcoal;          // (tooth, softness, smudge)
uniform float uOpacity;          // transparent style
layout(location = 0) out vec4 outColor;
layout(location = 1) out vec4 outAux;

vec2 atlasCoord(vec2 uv) {
  float wide = exp2(vTile.y);
  float s = (wide - 1.0 + wide * uv.x) / (exp2(uAtlas.y) - 1.0);
  return vec2(s, (vTile.x + uv.y) / uAtlas.x);
}

void main() {
  if (vUv.x < 0.0 || vUv.x > 1.0) discard;  // outside [texStart, 1 − texEnd]: no brush
  vec2 st = atlasCoord(vUv);
  float brush = texture(uBrush, st).a;
#if STYLE == 0
  {
    vec4 h = texture(uBrushHeight, st);
    if (h.a <= 1.0 / 256.0) discard;
    float a = vColor.a * brush;
    outColor = vec4(vColor.rgb * a, a);
    outAux = vec4(1.0 / 256.0, brush, 1.0 / 256.0, h.r);
  }
#elif STYLE == 1
  {
    vec2 p = gl_FragCoord.xy / uPixelsPerUnit;
    vec3 n = paperNormal(uPaper, p, uPaper3.x, uPaper3.y, uPaper3.z);
    vec3 t = normalize(vec3(vTangent, 0.0));
    float sinTheta = clamp(-dot(t, n), -0.999, 0.999);
    float density = (uPencilFactor + sinTheta / sqrt(1.0 - sinTheta * sinTheta)) / uPencilFactor;
    float a = clamp(vColor.a * brush * density, 0.0, 1.0);
    outColor = vec4(vColor.rgb * a, a);
    outAux = vec4(0.0);
  }
#elif STYLE == 2
  {
    vec2 p = gl_FragCoord.xy / uPixelsPerUnit;
    float h = paperHeight(uPaper, p, uPaper3.x);
    float level = 1.0 - brush * (0.4 + uCharcoal.x);
    float deposit = smoothstep(level - uCharcoal.y, level + uCharcoal.y, h);
    float a = vColor.a * max(deposit * smoothstep(0.0, 0.15, brush), uCharcoal.z * brush);
    outColor = vec4(vColor.rgb * a, a);
    outAux = vec4(a, 0.0, 0.0, 0.0);
  }
#else
  {
    float a = vColor.a * uOpacity * brush;
    outColor = vec4(vPigment.xyz * a, a);
    outAux = vec4(vColor.rgb * a, a);
  }
#endif
}
