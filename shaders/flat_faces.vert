// Flat shading lit before the draw, the vertex half: face_lighting.comp wrote each triangle's
// shade into its first vertex, which is no other triangle's first. A `flat` varying takes the
// value of the triangle's first vertex (its "provoking" vertex), so every fragment of the
// triangle gets the triangle's shade. The fragment half is flat.frag, as for flat.vert.
#include "interface.glsl"
#include "features.glsl"

layout(location = 0) in vec3 in_position;   // model space
layout(location = 2) in vec3 in_shade;      // for a triangle's first vertex: the triangle's shade
#if WITH_TWO_SIDED
layout(location = 3) in vec3 in_back_shade; // two-sided objects: the back side's shade
#endif

layout(location = 0) flat out vec3 v_shade;
layout(location = 1) flat out vec3 v_back_shade;

void main() {
    v_shade = in_shade;
    v_back_shade = vec3(0.0);
#if WITH_TWO_SIDED
    v_back_shade = in_back_shade;
#endif
    gl_Position = frame.projection * (object.model_view * vec4(in_position, 1.0));
}
