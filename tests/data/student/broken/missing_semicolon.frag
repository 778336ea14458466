// Syntax: the ';' at the end of a statement is missing. naga sees the next line's 'float'.
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 N = normalize(v_normal)
    float N_dot_V = max(dot(N, normalize(-v_position)), 0.0);
    out_color = vec4(material.kd.rgb * N_dot_V, 1.0);
}
