// The flat exercise's reference solution: flat shading in the fragment stage.
//
// The notes' triangle normal is N = (V1 − V0) × (V2 − V0): the cross product of two vectors in the
// triangle's plane. The fragment stage sees no vertices, but dFdx(P) and dFdy(P) — how the
// view-space position changes one pixel to the right and one pixel down — are two vectors in that
// same plane (P varies linearly over a flat triangle), so their cross product is the face normal.
// The screen's y axis points down, so dFdy(P) × dFdx(P) points toward the eye on a face the eye
// can see. The whole Phong model is then applied at the fragment with that one normal.
#include "interface.glsl"
#include "lighting.glsl"

layout(location = 0) in vec3 v_position; // view space
layout(location = 1) in vec3 v_normal;   // the interpolated vertex normal: not used here

layout(location = 0) out vec4 out_color;

void main() {
    vec3 N = normalize(cross(dFdy(v_position), dFdx(v_position)));
    out_color = vec4(phong_illumination(v_position, N), 1.0);
}
