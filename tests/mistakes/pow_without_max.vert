// Mistake: the specular power of R·V without max(R·V, 0) at the vertices: NaN.
#include "interface.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(location = 0) out vec3 v_shade;
layout(location = 1) out vec3 v_back_shade;

float power(float c, float n) {
    if (n == 0.0) {
        return 1.0; // pow(0, 0) is undefined in GLSL
    }
    return pow(c, n);
}

// The Phong model at the view-space point P with the unit normal N.
vec3 shade(vec3 P, vec3 N) {
    vec3 V = normalize(-P);
    vec3 I = material.emission.rgb + material.ka.rgb * frame.ambient.rgb;
    for (int l = 0; l < frame.light_count; l++) {
        Light light = frame.lights[l];
        vec3 L;
        float d = 0.0;
        if (light.kind == LIGHT_DIRECTIONAL) {
            L = -light.direction.xyz;
        } else {
            vec3 to_light = light.position.xyz - P;
            d = length(to_light);
            L = to_light / d;
        }
        float N_dot_L = dot(N, L);
        if (N_dot_L <= 0.0) {
            continue; // the light is behind the surface: no diffuse, no highlight
        }
        float attenuation = 1.0;
        if (light.kind != LIGHT_DIRECTIONAL) {
            vec3 clq = light.attenuation.xyz;
            attenuation *= 1.0 / (clq.x + clq.y * d + clq.z * d * d);
        }
        if (light.kind == LIGHT_SPOT) {
            float cos_angle = dot(-L, light.direction.xyz);
            float f_ang = 0.0;
            if (cos_angle >= light.spot.x) {
                float edge = 1.0;
                if (light.spot.y > light.spot.x) {
                    edge = clamp((cos_angle - light.spot.x) / (light.spot.y - light.spot.x), 0.0, 1.0);
                }
                f_ang = power(cos_angle, light.spot.z) * edge;
            }
            attenuation *= f_ang;
        }
        vec3 I_l = light.intensity.rgb;
        float cosine; // R.V (Phong), or N.H (Blinn's variant)
        if (material.specular_model == SPECULAR_BLINN) {
            vec3 H = normalize(L + V);
            cosine = dot(N, H);
        } else {
            vec3 R = reflect(-L, N);
            cosine = dot(R, V);
        }
        I += attenuation * (material.kd.rgb * I_l * max(N_dot_L, 0.0)
                            + material.ks.rgb * I_l * power(cosine, material.shininess));
    }
    return I;
}

void main() {
    vec4 P = object.model_view * vec4(in_position, 1.0);
    vec3 N = normalize(mat3(object.normal_matrix) * in_normal);
    v_shade = shade(P.xyz, N);
    v_back_shade = vec3(0.0);
    if (object.two_sided != 0) {
        v_back_shade = shade(P.xyz, -N);
    }
    gl_Position = frame.projection * P;
}
