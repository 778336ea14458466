// The per-term images ("AOVs", arbitrary output values): float attachments 1 to 7, written only
// by the *_aov variants of the pipelines (see docs/shader-interface.md). Alpha 1 marks coverage.

layout(location = 1) out vec4 out_position; // view-space position
layout(location = 2) out vec4 out_normal;   // view-space unit normal, as lit
layout(location = 3) out vec4 out_emission; // I_emit
layout(location = 4) out vec4 out_ambient;  // k_a I_a
layout(location = 5) out vec4 out_diffuse;  // sum_l f_rad f_ang k_d I_l (N.L)
layout(location = 6) out vec4 out_specular; // sum_l f_rad f_ang k_s I_l (R.V)^n
layout(location = 7) out vec4 out_cosines;  // x: N.L, y: R.V (N.H for Blinn), of lights[0]; z: object id

void write_aovs(vec3 P, vec3 N, PhongTerms terms, vec2 cosines) {
    out_position = vec4(P, 1.0);
    out_normal = vec4(N, 1.0);
    out_emission = vec4(terms.emission, 1.0);
    out_ambient = vec4(terms.ambient, 1.0);
    out_diffuse = vec4(terms.diffuse, 1.0);
    out_specular = vec4(terms.specular, 1.0);
    out_cosines = vec4(cosines, float(object.id), 1.0);
}
