// Gouraud shading, the vertex half ("Applying Phong Model at Vertices"):
//   1. the vertex normal comes in as an attribute (averaged on the CPU where needed),
//   2. the Phong model is applied at the vertex,
//   3. the shade leaves as a varying, which the rasterizer interpolates linearly over the triangle.
#include "interface.glsl"
#include "lighting.glsl"

layout(location = 0) in vec3 in_position; // model space
layout(location = 1) in vec3 in_normal;   // model space

layout(location = 0) out vec3 v_shade;    // the vertex shade, interpolated ("smooth shading")

void main() {
    vec4 P = object.model_view * vec4(in_position, 1.0);
    vec3 N = normalize(mat3(object.normal_matrix) * in_normal);
    vec3 shade = phong_illumination(P.xyz, N);
    if (object.clamp_vertex_shades != 0) {
        shade = clamp(shade, vec3(0.0), vec3(1.0)); // what OpenGL's fixed function does
    }
    v_shade = shade;
    gl_Position = frame.projection * P;
}
