// Types: the 4x4 normal matrix applied to a vec3 normal (Gouraud's vertex stage).
#include "interface.glsl"
#include "lighting.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(location = 0) out vec3 v_shade;
layout(location = 1) out vec3 v_back_shade;

void main() {
    vec4 P = object.model_view * vec4(in_position, 1.0);
    vec3 N = normalize(object.normal_matrix * in_normal);
    v_shade = phong_illumination(P.xyz, N);
    v_back_shade = vec3(0.0);
    gl_Position = frame.projection * P;
}
