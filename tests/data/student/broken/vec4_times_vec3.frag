// Types: a vec4 (the block member) multiplied by a vec3 (the light's colour).
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 N = normalize(v_normal);
    vec3 I_l = frame.lights[0].intensity.rgb;
    vec3 diffuse = material.kd * I_l * max(N.z, 0.0);
    out_color = vec4(diffuse, 1.0);
}
