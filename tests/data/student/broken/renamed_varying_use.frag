// v_normal renamed in its declaration, not where it is used.
#include "interface.glsl"
layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 normal;
layout(location = 0) out vec4 out_color;
void main() {
    vec3 N = normalize(v_normal);
    out_color = vec4(N, 1.0);
}
