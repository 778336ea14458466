// A deliberate mistake, for the picture docs/images/squash_model_matrix.png: fragment_lit.vert
// with the normal turned to view space by the model-view matrix instead of the normal matrix (its
// inverse transpose). Under a non-uniform scale the result is not perpendicular to the surface.
#include "interface.glsl"

layout(location = 0) in vec3 in_position; // model space
layout(location = 1) in vec3 in_normal;   // model space

layout(location = 0) out vec3 v_position; // view space
layout(location = 1) out vec3 v_normal;   // view space: wrong under a non-uniform scale

void main() {
    vec4 P = object.model_view * vec4(in_position, 1.0);
    v_position = P.xyz;
    v_normal = mat3(object.model_view) * in_normal; // WRONG: should be object.normal_matrix
    gl_Position = frame.projection * P;
}
