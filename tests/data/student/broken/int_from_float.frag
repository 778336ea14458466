// Types: an int variable initialised with a float.
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    int count = 2.0;
    out_color = vec4(material.kd.rgb / float(count), 1.0);
}
