// Gouraud shading, lit before the draw ("Applying Phong Model at Vertices"): the steps of
// vertex_lit.vert, once for every vertex of the mesh, in a compute pass. The draw that follows only
// positions the vertices and interpolates these shades (vertex_colors.vert + vertex_lit.frag).
// Why: a CPU rasterizer (lavapipe) runs vertex shaders on one thread, and shades a vertex again
// for every batch of triangles that shares it; a compute pass runs on every core, once per vertex.
#include "interface.glsl"
#include "lighting.glsl"
#include "vertex_shade.glsl"
#include "passes.glsl"

layout(local_size_x = PRELIGHT_GROUP) in;

// The mesh as the vertex shader would read it: position and normal (model space).
layout(set = 2, binding = PRELIGHT_IN_BINDING) readonly buffer Vertices {
    float vertices[];
} mesh;

// What the draw reads: position, front shade and, for two-sided variants, back shade.
layout(set = 2, binding = PRELIGHT_OUT_BINDING) buffer Shaded {
    float shaded[];
} lit;

// How many vertices, and the floats of one vertex in and out (the vertex layouts of
// src/mesh/layout.rs: PositionNormal in; Shaded, or ShadedTwoSided, out).
layout(push_constant) uniform Pass {
    uint vertex_count;
    uint in_floats;
    uint out_floats;
} pass;

vec3 read_vec3(uint at) {
    return vec3(mesh.vertices[at], mesh.vertices[at + 1u], mesh.vertices[at + 2u]);
}

void write_vec3(uint at, vec3 v) {
    lit.shaded[at] = v.x;
    lit.shaded[at + 1u] = v.y;
    lit.shaded[at + 2u] = v.z;
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pass.vertex_count) {
        return;
    }
    vec3 in_position = read_vec3(pass.in_floats * i);
    vec3 in_normal = read_vec3(pass.in_floats * i + 3u);
    vec4 P = object.model_view * vec4(in_position, 1.0);
    vec3 N = normalize(mat3(object.normal_matrix) * in_normal); // the normal matrix may scale
    uint stride = pass.out_floats;
    write_vec3(stride * i, in_position);
    write_vec3(stride * i + 3u, vertex_shade(P.xyz, N));
#if WITH_TWO_SIDED
    vec3 back = vec3(0.0);
    if (object.two_sided != 0) {
        back = vertex_shade(P.xyz, -N); // the back side faces the other way
    }
    write_vec3(stride * i + 6u, back);
#endif
}
