// Types: a built-in called with the wrong number of arguments.
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 N = normalize(v_normal);
    float N_dot_N = dot(N);
    out_color = vec4(vec3(N_dot_N), 1.0);
}
