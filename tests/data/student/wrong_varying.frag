// Reads a varying that fragment_lit.vert does not write.
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 2) in vec3 v_tangent;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(v_tangent, 1.0);
}
