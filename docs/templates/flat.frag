// The flat exercise: flat shading in the fragment stage. Start here.
//
//   vkshade render scenes/grade/flat/faceted.toml -o mine.png --frag my.frag
//   vkshade grade --exercise flat --frag my.frag
//
// Flat shading lights a triangle with one normal, its face normal (docs/triangle-normals.md,
// docs/flat-vs-smooth.md). The notes compute it from the vertices, N = (V1 − V0) × (V2 − V0), but
// a fragment stage sees no vertices — only the interpolated view-space position v_position. GLSL's
// dFdx(v_position) and dFdy(v_position) say how that position changes one pixel to the right and
// one pixel down the screen (the screen's y axis points down). Both lie in the triangle's plane.
//
// The lighting is done for you (lighting.glsl's phong_illumination: the whole Phong model at P
// with the unit normal N). Your part is N. docs/exercises.md, section "Flat shading", says how
// this is graded.
#include "interface.glsl"
#include "lighting.glsl"

layout(location = 0) in vec3 v_position; // view space
layout(location = 1) in vec3 v_normal;   // the interpolated vertex normal: smooth, not flat

layout(location = 0) out vec4 out_color;

void main() {
    // TODO: the face normal, from dFdx and dFdy of v_position: unit length, and pointing toward
    // the eye (the eye is at the origin of view space) on a face the eye sees.
    vec3 N = normalize(v_normal);
    out_color = vec4(phong_illumination(v_position, N), 1.0);
}
