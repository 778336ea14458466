// Syntax: a name spelt differently from its declaration (GLSL is case-sensitive).
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 N = normalize(v_normal);
    vec3 L = normalize(vec3(1.0, 1.0, 1.0));
    float N_dot_L = dot(N, L);
    out_color = vec4(material.kd.rgb * max(N_dot_l, 0.0), 1.0);
}
