// The lighting equation of the notes ("Shading in OpenGL", slide "Ambient+Diffuse+Specular
// Reflections", last form):
//
//   I = I_emit + k_a I_a + sum_l f_rad_atten * f_ang_atten * ( k_d I_l (N.L) + k_s I_l (R.V)^n )
//
// N: unit surface normal, L: unit vector from the surface to the light, V: unit vector from the
// surface to the eye, R: L reflected about N. Every vector is in view space. One function per term.
// The Rust twin of this file, in f64, is src/shading/reference.rs: keep them in step.
//
// Each scene pays only for what it uses: build.rs compiles this file once per combination of the
// WITH_* switches (features.glsl), and vkshade picks the variant that covers an object. With every
// switch on (the default) this is the whole equation. Read `#if WITH_SPOT` as "only when the scene
// has spot lights".
#include "features.glsl"

// From constants.glsl (src/shader_constants.rs, shared with the reference): MIN_LIGHT_DISTANCE,
// below which a point or spot light is "on" the surface (it has no direction, adds nothing), and
// MIN_ATTENUATION_DENOMINATOR, the smallest denominator of the radial attenuation (f_rad stays
// finite in f32).
#include "constants.glsl"

#if WITH_EMISSION
// Emission: light the surface gives off itself, added once and not lit ("Emission and attenuation").
vec3 emission_term() {
    return material.emission.rgb;
}
#endif

// Ambient: k_a I_a, the same from every direction ("Review: Phong Model").
vec3 ambient_term() {
    return material.ka.rgb * frame.ambient.rgb;
}

// Diffuse: k_d I_l (N.L), clamped at 0 so surfaces facing away get none.
vec3 diffuse_term(vec3 I_l, float N_dot_L) {
    return material.kd.rgb * I_l * max(N_dot_L, 0.0);
}

// max(cos, 0)^n, with n = 0 giving exactly 1: GLSL leaves pow(0, 0) undefined.
float specular_power(float cos_angle, float n) {
    if (n == 0.0) {
        return 1.0;
    }
    return pow(max(cos_angle, 0.0), n);
}

#if WITH_PHONG_SPECULAR || WITH_BLINN_SPECULAR
// The cosine the specular term raises to the power n: R.V (Phong, the notes' form) or N.H
// (Blinn's variant, with the half vector H between L and V).
float specular_cosine(vec3 N, vec3 L, vec3 V) {
#if WITH_PHONG_SPECULAR && WITH_BLINN_SPECULAR
    bool blinn = material.specular_model == SPECULAR_BLINN;
#else
    bool blinn = WITH_BLINN_SPECULAR != 0;
#endif
    if (blinn) {
        vec3 H = L + V;
        float length_H = length(H);
        if (length_H == 0.0) {
            return 0.0; // L = -V: no half vector, no highlight
        }
        return dot(N, H / length_H);
    }
    vec3 R = reflect(-L, N); // R = 2 (N.L) N - L
    return dot(R, V);
}

// Specular: k_s I_l (R.V)^n (or (N.H)^n for Blinn). Zero where N.L <= 0: a surface lit from
// behind has no highlight.
vec3 specular_term(vec3 I_l, vec3 N, vec3 L, vec3 V, float N_dot_L) {
    if (N_dot_L <= 0.0) {
        return vec3(0.0);
    }
    return material.ks.rgb * I_l * specular_power(specular_cosine(N, L, V), material.shininess);
}
#endif

// Whether frame.lights[l] is directional: known when the variant is compiled
// (DIRECTIONAL_SLOTS, features.glsl: the scene's directional lights come first), else light.kind.
bool is_directional(Light light, int l) {
#if DIRECTIONAL_SLOTS > 0
    return l < DIRECTIONAL_SLOTS;
#else
    return light.kind == LIGHT_DIRECTIONAL;
#endif
}

#if WITH_ATTENUATION
// Radial (distance) attenuation: f_rad_atten = 1 / (c + l d + q d^2). Directional lights have none.
float radial_attenuation(Light light, bool directional, float d) {
    if (directional) {
        return 1.0;
    }
    vec3 clq = light.attenuation.xyz;
    // The floor keeps f_rad finite in f32 when c = 0 and the light is very close.
    return 1.0 / max(clq.x + clq.y * d + clq.z * d * d, MIN_ATTENUATION_DENOMINATOR);
}
#endif

#if WITH_SPOT
// Angular (spot) attenuation: f_ang_atten = max(-L.D, 0)^exponent inside the cone, 0 outside,
// times the soft edge: a linear ramp in cos, 0 at the cutoff to 1 at the inner edge (not GLSL's
// smoothstep, whose S-curve is another fall-off). 1 for lights that are not spots.
float angular_attenuation(Light light, vec3 L) {
    if (light.kind != LIGHT_SPOT) {
        return 1.0;
    }
    float cos_angle = dot(-L, light.direction.xyz);
    float cos_cutoff = light.spot.x;
    float cos_inner = light.spot.y;
    if (cos_angle < cos_cutoff) {
        return 0.0;
    }
    float edge = 1.0;
    if (cos_inner > cos_cutoff) {
        edge = clamp((cos_angle - cos_cutoff) / (cos_inner - cos_cutoff), 0.0, 1.0);
    }
    return specular_power(cos_angle, light.spot.z) * edge;
}
#endif

// Unit vector from the surface point P to the light, and the distance d to it (`directional`:
// is_directional).
vec3 light_vector(Light light, bool directional, vec3 P, out float d) {
#if WITH_DIRECTIONAL && WITH_POSITIONAL
    if (directional) {
        d = 0.0;
        return -light.direction.xyz;
    }
#elif WITH_DIRECTIONAL
    d = 0.0;
    return -light.direction.xyz; // every light of this scene is directional
#endif
#if WITH_POSITIONAL
    vec3 to_light = light.position.xyz - P;
    d = length(to_light);
    if (d < MIN_LIGHT_DISTANCE) {
        return vec3(0.0); // the light sits on the surface: no direction, so N.L = 0
    }
    return to_light / d;
#elif !WITH_DIRECTIONAL
    d = 0.0;
    return vec3(0.0); // a scene without lights never calls this
#endif
}

// The terms of the equation at one point: emission, ambient, and the attenuated diffuse and
// specular light summed over all lights. Their sum is I.
struct PhongTerms {
    vec3 emission;
    vec3 ambient;
    vec3 diffuse;
    vec3 specular;
};

// V, the unit vector from P to the eye: a perspective eye sits at the view-space origin, an
// orthographic one infinitely far along +z.
vec3 view_vector(vec3 P) {
    float distance_to_eye = length(P);
    if (frame.orthographic != 0 || distance_to_eye == 0.0) {
        return vec3(0.0, 0.0, 1.0); // (a vertex exactly at the eye looks along +z too)
    }
    return -P / distance_to_eye;
}

// A unit normal from an interpolated one. Interpolation can shorten a normal to nothing (vertex
// normals that point opposite ways); then the triangle's own plane, from the screen-space
// derivatives of the position, gives the normal, turned towards the eye.
vec3 surface_normal(vec3 interpolated, vec3 P) {
    float length_N = length(interpolated);
    if (length_N > 1e-6) {
        return interpolated / length_N;
    }
    vec3 geometric = cross(dFdx(P), dFdy(P));
    float length_G = length(geometric);
    if (length_G == 0.0) {
        return vec3(0.0, 0.0, 1.0);
    }
    geometric /= length_G;
    return dot(geometric, view_vector(P)) < 0.0 ? -geometric : geometric;
}

// One light's share of the sum, f_rad_atten f_ang_atten (k_d I_l (N.L) + k_s I_l (R.V)^n), added to
// the diffuse and specular terms. The light is frame.lights[l]; V is the unit vector to the eye.
void add_light(inout PhongTerms terms, Light light, int l, vec3 P, vec3 N, vec3 V) {
    bool directional = is_directional(light, l);
    float d;
    vec3 L = light_vector(light, directional, P, d);
    float N_dot_L = dot(N, L);
    if (N_dot_L <= 0.0) {
        return; // facing away (or the light sits on the surface): this light adds nothing
    }
    float attenuation = 1.0;
#if WITH_ATTENUATION
    attenuation *= radial_attenuation(light, directional, d);
#endif
#if WITH_SPOT
    attenuation *= angular_attenuation(light, L);
#endif
    vec3 I_l = light.intensity.rgb;
    terms.diffuse += attenuation * diffuse_term(I_l, N_dot_L);
#if WITH_PHONG_SPECULAR || WITH_BLINN_SPECULAR
    terms.specular += attenuation * specular_term(I_l, N, L, V, N_dot_L);
#endif
}

// Evaluates every term at the view-space point P with unit normal N.
PhongTerms phong_terms(vec3 P, vec3 N) {
    vec3 V = view_vector(P);
    PhongTerms terms;
    terms.emission = vec3(0.0);
#if WITH_EMISSION
    terms.emission = emission_term();
#endif
    terms.ambient = ambient_term();
    terms.diffuse = vec3(0.0);
    terms.specular = vec3(0.0);
    // The sum over the lights (LIGHT_LOOP_BOUND: features.glsl).
    for (int l = 0; l < LIGHT_LOOP_BOUND; l++) {
        if (l < frame.light_count) {
            add_light(terms, frame.lights[l], l, P, N, V);
        }
    }
    return terms;
}

// The whole equation: I = I_emit + k_a I_a + sum_l f_rad f_ang (k_d I_l (N.L) + k_s I_l (R.V)^n).
vec3 phong_illumination(vec3 P, vec3 N) {
    PhongTerms terms = phong_terms(P, N);
    return terms.emission + terms.ambient + terms.diffuse + terms.specular;
}

// For students' shaders, which loop over the lights themselves: the same helpers with the
// light's kind tested at run time.
vec3 light_vector(Light light, vec3 P, out float d) {
    return light_vector(light, light.kind == LIGHT_DIRECTIONAL, P, d);
}

#if WITH_ATTENUATION
float radial_attenuation(Light light, float d) {
    return radial_attenuation(light, light.kind == LIGHT_DIRECTIONAL, d);
}
#endif

#ifdef VKSHADE_AOV
// For the per-term images (AOVs): N.L and the specular cosine of the first light, 0 without lights.
vec2 first_light_cosines(vec3 P, vec3 N) {
    if (frame.light_count == 0) {
        return vec2(0.0);
    }
    float d;
    vec3 L = light_vector(frame.lights[0], is_directional(frame.lights[0], 0), P, d);
    return vec2(dot(N, L), specular_cosine(N, L, view_vector(P)));
}
#endif
