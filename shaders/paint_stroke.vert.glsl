#version 450 core
// Stroke ribbons of the painter (paper §9; spec strokes.md §6): all strokes of a pass in one
// vertex buffer, positions in canvas units (x right, y up, M = max(W, H) pixels per unit).
layout(location = 0) in vec2 aPosition;  // canvas units
layout(location = 1) in vec2 aUv;        // (u along the brush after the texStart/texEnd remap, v across)
layout(location = 2) in vec4 aColor;     // linear straight RGBA; transparent style: (pigment residual, alpha)
layout(location = 3) in vec2 aTile;      // (brush variant, length level), whole numbers
layout(location = 4) in vec2 aTangent;   // unit centre-line direction of the segment
layout(location = 5) in vec4 aPigment;   // transparent style: pigment concentrations c0..c3
uniform vec2 uCanvasToNdc;               // (2M/W, 2M/H)
out vec2 vUv;
out vec4 vColor;
flat out vec2 vTile;
out vec2 vTangent;
out vec4 vPigment;

void main() {
  vUv = aUv;
  vColor = aColor;
  vTile = aTile;
  vTangent = aTangent;
  vPigment = aPigment;
  gl_Position = vec4(aPosition * uCanvasToNdc - 1.0, 0.0, 1.0);
}
