// Types: the colour computed as a vec3 written to the vec4 output.
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 N = normalize(v_normal);
    vec3 I = material.kd.rgb * max(N.z, 0.0);
    out_color = I;
}
