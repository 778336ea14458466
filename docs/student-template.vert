// Your Gouraud shading vertex shader: start here. The Phong model is applied at each vertex
// ("Applying Phong Model at Vertices"); the rasterizer interpolates the shades you write.
//
//   vkshade render scenes/sphere.toml -o mine.png --vert my.vert
//   vkshade grade --vert my.vert
//
// The interface (docs/shader-interface.md, "Students' shaders"): the blocks `frame`, `object` and
// `material` of interface.glsl; in: the model-space position and normal; out: the shade of the
// front side (v_shade) and, for two-sided objects, of the back side (v_back_shade), which
// vkshade's vertex_lit.frag interpolates and shows. Light in view space: the eye is at the
// origin, and frame.lights[] are already in view space. The steps are the notes':
//   1. the vertex normal to view space, through the normal matrix, renormalized,
//   2. the Phong model applied at the vertex,
//   3. the shade out as a varying, interpolated over the triangle.
// docs/exercises.md walks through it; grading scenes and the mistakes they catch are listed there.
#include "interface.glsl"

layout(location = 0) in vec3 in_position; // model space
layout(location = 1) in vec3 in_normal;   // model space

layout(location = 0) out vec3 v_shade;      // the front side's shade
layout(location = 1) out vec3 v_back_shade; // the back side's shade (two-sided objects)

// The Phong model at the view-space point P with unit normal N:
//   I = I_emit + k_a I_a + sum_l f_rad f_ang (k_d I_l (N.L) + k_s I_l (R.V)^n)
vec3 vertex_shade(vec3 P, vec3 N) {
    vec3 I = material.emission.rgb + material.ka.rgb * frame.ambient.rgb;
    for (int l = 0; l < frame.light_count; l++) {
        Light light = frame.lights[l];
        // TODO: the light's share of the sum. L, the unit vector to the light: -direction for
        // LIGHT_DIRECTIONAL, towards light.position otherwise (with f_rad = 1 / (c + l d + q d^2),
        // light.attenuation.xyz = (c, l, q)); for LIGHT_SPOT also f_ang (docs/phong-model.md,
        // "Emission and attenuation"). Nothing where N.L <= 0. The diffuse term
        // k_d I_l (N.L), and the specular term k_s I_l (R.V)^n with R = reflect(-L, N), or
        // (N.H)^n with H = normalize(L + V) where material.specular_model == SPECULAR_BLINN.
    }
    return I;
}

void main() {
    vec4 P = object.model_view * vec4(in_position, 1.0);
    // TODO: the normal in view space, N = normalize(mat3(object.normal_matrix) * in_normal):
    // the normal matrix (the inverse transpose of model_view) keeps it perpendicular to the
    // surface under non-uniform scale; this line is wrong there.
    vec3 N = normalize(mat3(object.model_view) * in_normal);
    v_shade = vertex_shade(P.xyz, N);
    v_back_shade = vec3(0.0);
    if (object.two_sided != 0) {
        v_back_shade = vertex_shade(P.xyz, -N); // the back side faces the other way
    }
    gl_Position = frame.projection * P;
}
