// WRONG: the derivatives of the interpolated normal in place of the position: they say how the smooth normal turns, not which way the face looks.
#include "interface.glsl"
#include "lighting.glsl"

layout(location = 0) in vec3 v_position; // view space
layout(location = 1) in vec3 v_normal;   // the interpolated vertex normal: smooth, not flat

layout(location = 0) out vec4 out_color;

void main() {
    vec3 right = dFdx(v_normal); // one pixel to the right
    vec3 down = dFdy(v_normal);  // one pixel down: the screen's y points down
    vec3 N = -normalize(cross(right, down)); // right x down points away from the eye
    out_color = vec4(phong_illumination(v_position, N), 1.0);
}
