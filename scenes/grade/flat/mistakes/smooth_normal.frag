// WRONG: the interpolated vertex normal, as the template has it: smooth (Phong) shading, not one normal per face.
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
