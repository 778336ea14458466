// A typo: the compiler names this file, the line and the column.
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 N = normalize(v_normal);
    out_color = vec4(material.kd.rgb * max(N.z, 0.0) + frame.ambiant.rgb, 1.0);
}
