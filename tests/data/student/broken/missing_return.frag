// Types: a function that promises a float and never returns one.
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

float lambert(vec3 N, vec3 L) {
    max(dot(N, L), 0.0);
}

void main() {
    vec3 N = normalize(v_normal);
    out_color = vec4(material.kd.rgb * lambert(N, vec3(0.0, 0.0, 1.0)), 1.0);
}
