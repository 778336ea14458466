// Interface: a Phong fragment stage graded as Gouraud's (--pipeline gouraud): vertex_lit.vert
// passes the shades, not the normal.
// pipeline: gouraud
#include "interface.glsl"

layout(location = 0) in vec3 v_shade;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(v_shade * normalize(v_normal).z, 1.0);
}
