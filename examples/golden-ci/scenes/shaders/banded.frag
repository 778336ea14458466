// A project's own fragment stage (vkshade's shader interface, docs/shader-interface.md): the
// ambient term plus the diffuse term of each light, with N.L quantized into three bands.
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;

layout(location = 0) out vec4 out_color;

// N.L rounded down to 0, 1/3, 2/3 or 1.
float banded(float n_dot_l) {
    return floor(clamp(n_dot_l, 0.0, 1.0) * 3.0) / 3.0;
}

void main() {
    vec3 N = normalize(v_normal);
    vec3 I = material.ka.rgb * frame.ambient.rgb;
    for (int l = 0; l < frame.light_count; l++) {
        Light light = frame.lights[l];
        vec3 L = light.kind == LIGHT_DIRECTIONAL
            ? -light.direction.xyz
            : normalize(light.position.xyz - v_position);
        I += material.kd.rgb * light.intensity.rgb * banded(dot(N, L));
    }
    out_color = vec4(I, 1.0);
}
