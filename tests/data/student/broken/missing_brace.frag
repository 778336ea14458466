// Syntax: the '}' of the if is missing; the compiler only notices at the end of the file.
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    vec3 N = normalize(v_normal);
    out_color = vec4(material.ka.rgb * frame.ambient.rgb, 1.0);
    if (N.z > 0.0) {
        out_color.rgb += material.kd.rgb * N.z;
    out_color.a = 1.0;
}
