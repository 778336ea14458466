// WRONG: the diffuse step tested before the highlight: a highlight on the light tone is never shown.
#include "interface.glsl"

layout(location = 0) in vec3 v_position; // view space
layout(location = 1) in vec3 v_normal;   // view space, interpolated: not unit length

layout(location = 0) out vec4 out_color;

// Rec. 709 luminance: how much light I is, as one number.
float luminance(vec3 I) {
    return dot(I, vec3(0.2126, 0.7152, 0.0722));
}

// c^n, with 0^0 = 1 (pow(0, 0) is undefined in GLSL) and a negative c counted as 0.
float power(float c, float n) {
    if (n == 0.0) {
        return 1.0;
    }
    return pow(max(c, 0.0), n);
}

void main() {
    vec3 P = v_position;
    vec3 N = normalize(v_normal);
    vec3 V = normalize(-P);
    if (object.two_sided != 0 && !gl_FrontFacing) {
        N = -N;
    }
    float diffuse_amount = 0.0;
    float highlight_amount = 0.0;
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
        float attenuation = 1.0; // f_rad f_ang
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
        float N_dot_L = dot(N, L);
        if (N_dot_L <= 0.0) {
            continue; // behind the surface: neither amount
        }
        float weight = attenuation * luminance(light.intensity.rgb);
        diffuse_amount += weight * N_dot_L;
        float cosine;
        if (material.specular_model == SPECULAR_BLINN) {
            cosine = dot(N, normalize(L + V));
        } else {
            cosine = dot(reflect(-L, N), V);
        }
        highlight_amount += weight * power(cosine, material.shininess);
    }
    vec3 colour = material.toon_dark.rgb;
    if (diffuse_amount > material.toon_thresholds.x) {
        colour = material.toon_light.rgb;
    } else if (highlight_amount > material.toon_thresholds.y) {
        colour = material.toon_highlight.rgb;
    }
    out_color = vec4(colour, 1.0);
}
