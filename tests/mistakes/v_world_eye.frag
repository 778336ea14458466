// Mistake: V toward the camera's world-space position (0, 0, 3) from a view-space P.
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;

layout(location = 0) out vec4 out_color;

float power(float c, float n) {
    if (n == 0.0) {
        return 1.0; // pow(0, 0) is undefined in GLSL
    }
    return pow(max(c, 0.0), n);
}

void main() {
    vec3 P = v_position;
    vec3 N = normalize(v_normal);
    vec3 V = normalize(vec3(0.0, 0.0, 3.0) - P);
    if (object.two_sided != 0 && !gl_FrontFacing) {
        N = -N; // a back face of a two-sided object is lit from its own side
    }
    vec3 diffuse = vec3(0.0);
    vec3 specular = vec3(0.0);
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
        diffuse += attenuation * (material.kd.rgb * I_l * max(N_dot_L, 0.0));
        float cosine; // R.V (Phong), or N.H (Blinn's variant)
        if (material.specular_model == SPECULAR_BLINN) {
            vec3 H = normalize(L + V);
            cosine = dot(N, H);
        } else {
            vec3 R = reflect(-L, N);
            cosine = dot(R, V);
        }
        specular += attenuation * (material.ks.rgb * I_l * power(cosine, material.shininess));
    }
    vec3 I = material.emission.rgb + material.ka.rgb * frame.ambient.rgb + diffuse + specular;
    out_color = vec4(I, 1.0);
}
