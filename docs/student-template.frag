// Your Phong shading fragment shader: start here.
//
//   vkshade render scenes/sphere.toml -o mine.png --frag my.frag
//   vkshade grade --frag my.frag
//
// The interface (docs/shader-interface.md): the blocks `frame`, `object` and `material` of
// interface.glsl; from the vertex stage (fragment_lit.vert) the view-space position and the
// interpolated normal; out: the linear colour. Everything is in view space: the eye is at the
// origin, so V = normalize(-P) (the grading scenes all use perspective cameras).
//
// docs/exercises.md walks through the exercise, the grading scenes and what each catches.
//
// `#include` looks beside this file first, then in vkshade's own shaders: "interface.glsl" is
// required; "lighting.glsl" has the reference's helpers (radial_attenuation, angular_attenuation,
// light_vector, specular_power, ...) if you want them, but then you are using, not writing, them.
#include "interface.glsl"

layout(location = 0) in vec3 v_position; // view space
layout(location = 1) in vec3 v_normal;   // view space, interpolated: not unit length

layout(location = 0) out vec4 out_color;

void main() {
    vec3 P = v_position;
    vec3 N = normalize(v_normal); // interpolation shortens normals
    vec3 V = normalize(-P);
    // TODO: two-sided lighting: for an object with object.two_sided != 0, a back face
    // (!gl_FrontFacing) is lit with -N (docs/shader-interface.md, section "`Object`").

    // I = I_emit + k_a I_a + sum_l f_rad f_ang (k_d I_l (N.L) + k_s I_l (R.V)^n)
    vec3 I = material.emission.rgb + material.ka.rgb * frame.ambient.rgb;
    for (int l = 0; l < frame.light_count; l++) {
        Light light = frame.lights[l];
        vec3 L;
        float f_rad = 1.0;
        if (light.kind == LIGHT_DIRECTIONAL) {
            L = -light.direction.xyz;
        } else {
            vec3 to_light = light.position.xyz - P;
            float d = length(to_light);
            L = to_light / d;
            vec3 clq = light.attenuation.xyz;
            f_rad = 1.0 / (clq.x + clq.y * d + clq.z * d * d);
        }
        float f_ang = 1.0;
        // TODO: spot lights (light.kind == LIGHT_SPOT): light.spot.x = cos(cutoff),
        // light.spot.y = cos(inner edge), light.spot.z = exponent. The formula for f_ang is in
        // docs/phong-model.md, section "Emission and attenuation" (the soft edge is a linear
        // ramp in cos, not smoothstep).
        float N_dot_L = dot(N, L);
        if (N_dot_L <= 0.0) {
            continue;
        }
        I += f_rad * f_ang * material.kd.rgb * light.intensity.rgb * N_dot_L;
        // TODO: the specular term k_s I_l (R.V)^n, with R = reflect(-L, N); for a Blinn material
        // (material.specular_model == SPECULAR_BLINN) (N.H)^n with H = normalize(L + V).
        // docs/phong-model.md, section "Specular: k_s I_l (R·V)^n".
    }
    out_color = vec4(I, 1.0);
}
