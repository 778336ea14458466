// Includes: the lighting helpers' file misspelt.
#include "interface.glsl"
#include "lightning.glsl"

layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(phong_illumination(v_position, normalize(v_normal)), 1.0);
}
