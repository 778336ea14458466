// a loose uniform, OpenGL's habit.
#include "interface.glsl"
layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

uniform vec3 lightPos;
void main() {
    out_color = vec4(normalize(lightPos - v_position), 1.0);
}
