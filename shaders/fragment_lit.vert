// Phong shading, the vertex half ("Normal-Vector Interpolation Surface Rendering"):
// no lighting here; the view-space position and normal leave as varyings to be interpolated.
#include "interface.glsl"

layout(location = 0) in vec3 in_position; // model space
layout(location = 1) in vec3 in_normal;   // model space

layout(location = 0) out vec3 v_position; // view space
layout(location = 1) out vec3 v_normal;   // view space; not unit length (the normal matrix may
                                          // scale, interpolation shortens it): the fragment
                                          // stage renormalizes

void main() {
    vec4 P = object.model_view * vec4(in_position, 1.0);
    v_position = P.xyz;
    v_normal = mat3(object.normal_matrix) * in_normal;
    gl_Position = frame.projection * P;
}
