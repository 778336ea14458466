// Interface: the colour output declared as a vec3.
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec3 out_color;

void main() {
    out_color = material.kd.rgb * max(normalize(v_normal).z, 0.0);
}
