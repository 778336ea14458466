// Phong shading lit once per pixel: the lighting equation of fragment_lit.frag, run by a
// full-screen pass over the surface that surface.frag wrote, instead of once per fragment of
// every triangle (small triangles are shaded in whole 2x2 quads, so a forward fragment stage runs
// several times per covered pixel). Same P, same N, same functions: the same colour.
#include "interface.glsl"
#include "lighting.glsl"
#include "surface.glsl"
#include "surface_images.glsl"

layout(location = 0) out vec4 out_color;

#ifdef VKSHADE_AOV
#include "aov_outputs.glsl"
#endif

void main() {
    vec3 P, N;
    if (!surface_here(P, N)) {
        discard;
    }
    out_color = vec4(phong_illumination(P, N), 1.0);
#ifdef VKSHADE_AOV
    write_aovs(P, N, phong_terms(P, N), first_light_cosines(P, N));
#endif
}
