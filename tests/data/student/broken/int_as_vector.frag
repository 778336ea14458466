// vec3 I = 0 is an int, not a vec3.
#include "interface.glsl"
layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 I = 0;
    out_color = vec4(I, 1.0);
}
