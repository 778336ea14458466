// Gouraud shading, the fragment half: the interpolated vertex shade is the colour.
// No lighting happens here; that is the whole point (and the whole problem) of Gouraud shading.
// The vertex-colors pipeline (shades computed on the CPU) ends here too.
#include "interface.glsl"
#include "features.glsl"

layout(location = 0) in vec3 v_shade;
#if WITH_TWO_SIDED
layout(location = 1) in vec3 v_back_shade; // two-sided objects only
#endif

#ifdef VKSHADE_AOV
layout(location = 2) in vec3 v_position;
layout(location = 3) in vec3 v_normal;
layout(location = 4) in vec3 v_emission;
layout(location = 5) in vec3 v_ambient;
layout(location = 6) in vec3 v_diffuse;
layout(location = 7) in vec3 v_specular;
layout(location = 8) in vec2 v_cosines;
layout(location = 9) in vec3 v_back_diffuse;
layout(location = 10) in vec3 v_back_specular;
layout(location = 11) in vec2 v_back_cosines;
#include "lighting.glsl"
#include "aov_outputs.glsl"
#endif

layout(location = 0) out vec4 out_color;

void main() {
    bool back_side = false;
    out_color = vec4(v_shade, 1.0);
#if WITH_TWO_SIDED
    back_side = object.two_sided != 0 && !gl_FrontFacing;
    if (back_side) {
        out_color = vec4(v_back_shade, 1.0);
    }
#endif
#ifdef VKSHADE_AOV
    vec3 N = surface_normal(v_normal, v_position);
    PhongTerms terms;
    terms.emission = v_emission;
    terms.ambient = v_ambient;
    if (back_side) {
        terms.diffuse = v_back_diffuse;
        terms.specular = v_back_specular;
        write_aovs(v_position, -N, terms, v_back_cosines);
    } else {
        terms.diffuse = v_diffuse;
        terms.specular = v_specular;
        write_aovs(v_position, N, terms, v_cosines);
    }
#endif
}
