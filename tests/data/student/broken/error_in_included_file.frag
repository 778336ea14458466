// Includes: the mistake is in the student's own included file; the message names that file.
#include "interface.glsl"
#include "my_helpers.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(material.kd.rgb * lambert(normalize(v_normal), vec3(0.0, 0.0, 1.0)), 1.0);
}
