// WRONG: right x down, not negated: the normal points away from the eye, so the faces the eye sees are lit from behind (dark).
#include "interface.glsl"
#include "lighting.glsl"

layout(location = 0) in vec3 v_position; // view space
layout(location = 1) in vec3 v_normal;   // the interpolated vertex normal: smooth, not flat

layout(location = 0) out vec4 out_color;

void main() {
    vec3 right = dFdx(v_position); // one pixel to the right
    vec3 down = dFdy(v_position);  // one pixel down: the screen's y points down
    vec3 N = normalize(cross(right, down)); // right x down points away from the eye
    out_color = vec4(phong_illumination(v_position, N), 1.0);
}
