// Interface: v_position and v_normal at each other's location. Both are vec3, so only the names
// show the mistake.
#include "interface.glsl"

layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec3 v_position;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(normalize(v_normal) * 0.5 + 0.5, 1.0);
}
