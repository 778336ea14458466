// WRONG: the derivatives of gl_FragCoord (window space: pixels and depth) in place of the view-space position: not the surface's normal.
#include "interface.glsl"
#include "lighting.glsl"

layout(location = 0) in vec3 v_position; // view space
layout(location = 1) in vec3 v_normal;   // the interpolated vertex normal: smooth, not flat

layout(location = 0) out vec4 out_color;

void main() {
    vec3 right = dFdx(gl_FragCoord.xyz); // one pixel to the right
    vec3 down = dFdy(gl_FragCoord.xyz);  // one pixel down: the screen's y points down
    vec3 N = -normalize(cross(right, down)); // right x down points away from the eye
    out_color = vec4(phong_illumination(v_position, N), 1.0);
}
