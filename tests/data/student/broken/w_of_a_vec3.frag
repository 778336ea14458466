// Types: the .w component of a vec3.
#include "interface.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    float depth = -v_position.w;
    out_color = vec4(vec3(depth / 10.0), 1.0);
}
