// Types: an if on a float instead of a comparison.
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 N = normalize(v_normal);
    float N_dot_L = dot(N, -frame.lights[0].direction.xyz);
    out_color = vec4(material.ka.rgb * frame.ambient.rgb, 1.0);
    if (N_dot_L) {
        out_color.rgb += material.kd.rgb * N_dot_L;
    }
}
