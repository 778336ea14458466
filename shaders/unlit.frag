// The raster floor: k_d as the colour, no lighting at all (what drawing the triangles costs).
#include "interface.glsl"

layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(material.kd.rgb, 1.0);
}
