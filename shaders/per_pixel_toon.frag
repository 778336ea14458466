// Toon shading lit once per pixel: toon.frag's thresholds, run by a full-screen pass over the
// surface that surface.frag wrote (see per_pixel_lit.frag).
#include "interface.glsl"
#include "lighting.glsl"
#include "surface.glsl"
#include "surface_images.glsl"

layout(location = 0) out vec4 out_color;

#ifdef VKSHADE_AOV
#include "aov_outputs.glsl"
#endif

#include "toon.glsl"

void main() {
    vec3 P, N;
    if (!surface_here(P, N)) {
        discard;
    }
    out_color = vec4(toon_shade(P, N), 1.0);
#ifdef VKSHADE_AOV
    write_aovs(P, N, phong_terms(P, N), first_light_cosines(P, N));
#endif
}
