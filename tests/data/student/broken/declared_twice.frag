// Syntax: a variable declared twice in the same block instead of assigned.
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 N = normalize(v_normal);
    vec3 I = material.ka.rgb * frame.ambient.rgb;
    vec3 I = I + material.kd.rgb * max(N.z, 0.0);
    out_color = vec4(I, 1.0);
}
