// Interface: a varying declared without layout(location = N).
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(normalize(v_normal), 1.0);
}
