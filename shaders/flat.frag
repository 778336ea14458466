// Flat shading, the fragment half: the triangle's one shade, as it came from the vertex stage.
#include "interface.glsl"
#include "features.glsl"

layout(location = 0) flat in vec3 v_shade;
layout(location = 1) flat in vec3 v_back_shade;

layout(location = 0) out vec4 out_color;

void main() {
    bool back_side = false;
#if WITH_TWO_SIDED
    back_side = object.two_sided != 0 && !gl_FrontFacing;
#endif
    if (back_side) {
        out_color = vec4(v_back_shade, 1.0);
    } else {
        out_color = vec4(v_shade, 1.0);
    }
}
