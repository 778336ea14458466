// Phong shading, the fragment half ("Applying Phong model at each fragment"):
// the interpolated normal is renormalized, then the whole lighting equation runs per fragment.
#include "interface.glsl"
#include "lighting.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;

layout(location = 0) out vec4 out_color;

#ifdef VKSHADE_AOV
#include "aov_outputs.glsl"
#endif

void main() {
    vec3 N = surface_normal(v_normal, v_position); // interpolation shortens normals: renormalize
#if WITH_TWO_SIDED
    if (object.two_sided != 0 && !gl_FrontFacing) {
        N = -N; // a back face is lit as seen from its own side
    }
#endif
    out_color = vec4(phong_illumination(v_position, N), 1.0);
#ifdef VKSHADE_AOV
    write_aovs(v_position, N, phong_terms(v_position, N), first_light_cosines(v_position, N));
#endif
}
