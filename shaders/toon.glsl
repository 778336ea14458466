// Toon shading's thresholds ("Simple Non-Photorealistic Rendering", the notes' last slide):
// the lighting computed as for Phong shading, then stepped into two tones and a highlight.
// Shared by toon.frag (lit in the draw) and per_pixel_toon.frag (lit once per pixel).
// Needs interface.glsl and lighting.glsl first.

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
