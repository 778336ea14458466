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

#include "toon.glsl"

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
