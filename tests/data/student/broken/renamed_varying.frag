// v_normal renamed to v_norm, declaration and uses alike.
#include "interface.glsl"
layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_norm;
layout(location = 0) out vec4 out_color;
void main() {
    vec3 N = normalize(v_norm);
    out_color = vec4(N, 1.0);
}
