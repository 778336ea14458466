// Syntax: a built-in function misspelt (British spelling).
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 N = normalise(v_normal);
    out_color = vec4(N, 1.0);
}
