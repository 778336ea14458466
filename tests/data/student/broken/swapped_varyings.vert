// Interface: a Phong vertex stage that writes the position and the normal at each other's
// location (graded with vkshade's fragment_lit.frag: see the pipeline line).
// pipeline: phong
#include "interface.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(location = 0) out vec3 v_normal;
layout(location = 1) out vec3 v_position;

void main() {
    vec4 P = object.model_view * vec4(in_position, 1.0);
    v_position = P.xyz;
    v_normal = mat3(object.normal_matrix) * in_normal;
    gl_Position = frame.projection * P;
}
