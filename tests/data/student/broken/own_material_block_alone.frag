// the student's own Material block, used alone.
#include "interface.glsl"
layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

layout(set = 1, binding = 1) uniform MaterialBlock {
    vec3 ka;
    vec3 kd;
} mtl;
void main() {
    out_color = vec4(mtl.kd * frame.ambient.rgb, 1.0);
}
