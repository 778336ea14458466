// Simple non-photorealistic rendering ("Simple Non-Photorealistic Rendering", the notes' last
// slide): "only two colors for diffuse, one color for highlights". The lighting is computed as
// for Phong shading, then thresholded into hard steps instead of being used as a colour:
//
//   diffuse amount   d = sum_l f_rad f_ang lum(I_l) max(N.L, 0)
//   highlight amount h = sum_l f_rad f_ang lum(I_l) (R.V)^n      (N.H for Blinn; where N.L > 0)
//   colour = toon_highlight        if h > highlight threshold
//            toon_light            else if d > toon threshold
//            toon_dark             otherwise
//
// lum(I_l) is the light's luminance, so several lights add up before the step. The silhouette's
// black line is the separate outline pass (outline.vert).
#include "interface.glsl"
#include "lighting.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;

layout(location = 0) out vec4 out_color;

#ifdef VKSHADE_AOV
#include "aov_outputs.glsl"
#endif

// Rec. 709 luminance: how much light I_l is, as one number.
float luminance(vec3 I) {
    return dot(I, vec3(0.2126, 0.7152, 0.0722));
}

// One light's share (frame.lights[l]) of the diffuse (x) and highlight (y) amounts.
void add_toon_light(inout vec2 amounts, Light light, int l, vec3 P, vec3 N, vec3 V) {
    bool directional = is_directional(light, l);
    float d;
    vec3 L = light_vector(light, directional, P, d);
    float N_dot_L = dot(N, L);
    if (N_dot_L <= 0.0) {
        return;
    }
    float attenuation = luminance(light.intensity.rgb);
#if WITH_ATTENUATION
    attenuation *= radial_attenuation(light, directional, d);
#endif
#if WITH_SPOT
    attenuation *= angular_attenuation(light, L);
#endif
    amounts.x += attenuation * N_dot_L;
#if WITH_PHONG_SPECULAR || WITH_BLINN_SPECULAR
    amounts.y += attenuation * specular_power(specular_cosine(N, L, V), material.shininess);
#endif
}

// The diffuse (x) and highlight (y) amounts at P, summed over the lights.
vec2 toon_amounts(vec3 P, vec3 N) {
    vec3 V = view_vector(P);
    vec2 amounts = vec2(0.0);
    for (int l = 0; l < LIGHT_LOOP_BOUND; l++) {
        if (l < frame.light_count) {
            add_toon_light(amounts, frame.lights[l], l, P, N, V);
        }
    }
    return amounts;
}

// Two tones and a highlight, with hard steps.
vec3 toon_shade(vec3 P, vec3 N) {
    vec2 amounts = toon_amounts(P, N);
    if (amounts.y > material.toon_thresholds.y) {
        return material.toon_highlight.rgb;
    }
    if (amounts.x > material.toon_thresholds.x) {
        return material.toon_light.rgb;
    }
    return material.toon_dark.rgb;
}

void main() {
    vec3 N = surface_normal(v_normal, v_position);
#if WITH_TWO_SIDED
    if (object.two_sided != 0 && !gl_FrontFacing) {
        N = -N;
    }
#endif
    out_color = vec4(toon_shade(v_position, N), 1.0);
#ifdef VKSHADE_AOV
    write_aovs(v_position, N, phong_terms(v_position, N), first_light_cosines(v_position, N));
#endif
}
