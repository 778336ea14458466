// The per-pixel lighting path, first pass: the surface seen at each pixel, written down instead
// of lit (after fragment_lit.vert, whose varyings it receives). The depth test keeps the nearest
// surface; the lighting pass (per_pixel_lit.frag) then lights each pixel once.
#include "interface.glsl"
#include "lighting.glsl"
#include "surface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;

layout(location = 0) out vec4 out_surface_position;
layout(location = 1) out vec4 out_surface_normal;

void main() {
    vec3 N = surface_normal(v_normal, v_position); // as fragment_lit.frag: renormalized
#if WITH_TWO_SIDED
    if (object.two_sided != 0 && !gl_FrontFacing) {
        N = -N; // a back face is lit as seen from its own side
    }
#endif
    out_surface_position = vec4(v_position, float(part.tag));
    out_surface_normal = vec4(N, 0.0);
}
