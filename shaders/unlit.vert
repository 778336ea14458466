// The raster floor of the benchmarks: the same geometry as every other pipeline, no lighting.
#include "interface.glsl"

layout(location = 0) in vec3 in_position; // model space

void main() {
    gl_Position = frame.projection * (object.model_view * vec4(in_position, 1.0));
}
