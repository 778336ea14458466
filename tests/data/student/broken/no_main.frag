// Interface: the entry point misspelt.
#include "interface.glsl"

layout(location = 0) out vec4 out_color;

void mian() {
    out_color = vec4(material.kd.rgb, 1.0);
}
