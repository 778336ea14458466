// The notes' other way of per-vertex shading: "vertex colors become vertex shades and can be sent
// to the vertex shader as a vertex attribute". The shades were computed on the CPU (by the f64
// reference, src/shading/reference.rs); this shader only positions the vertex and passes them on.
// The fragment half is vertex_lit.frag, the same as Gouraud's.
#include "interface.glsl"
#include "features.glsl"

layout(location = 0) in vec3 in_position;   // model space
layout(location = 2) in vec3 in_shade;      // the vertex shade, lit on the CPU
#if WITH_TWO_SIDED
layout(location = 3) in vec3 in_back_shade; // two-sided objects: the back side's shade
#endif

layout(location = 0) out vec3 v_shade;
#if WITH_TWO_SIDED
layout(location = 1) out vec3 v_back_shade;
#endif

void main() {
    v_shade = in_shade;
#if WITH_TWO_SIDED
    v_back_shade = in_back_shade;
#endif
    gl_Position = frame.projection * (object.model_view * vec4(in_position, 1.0));
}
