// The outline's push (outline.glsl), once for every vertex of the hull, in a compute pass before
// the draw. Why: a CPU rasterizer (lavapipe) runs vertex shaders on one thread, and shades a
// vertex again for every batch of triangles that shares it; a compute pass runs on every core,
// once per vertex. The draw's vertex stage (outline_pushed.vert) then only passes the pushed
// vertices on, and outline_cull.comp can test each triangle before it is drawn.
#include "interface.glsl"
#include "outline.glsl"
#include "passes.glsl"

layout(local_size_x = PRELIGHT_GROUP) in;

// The hull as the vertex shader would read it: position and smoothed normal (model space).
layout(set = 2, binding = PRELIGHT_IN_BINDING) readonly buffer Vertices {
    float vertices[];
} mesh;

// What the draw reads: the pushed vertex, in clip space.
layout(set = 2, binding = PRELIGHT_OUT_BINDING) buffer Pushed {
    vec4 positions[];
} pushed;

// How many vertices, and the floats of one vertex in and out (the vertex layouts of
// src/mesh/layout.rs: Outline in, ClipPosition out).
layout(push_constant) uniform Pass {
    uint vertex_count;
    uint in_floats;
    uint out_floats;
} pass;

vec3 read_vec3(uint at) {
    return vec3(mesh.vertices[at], mesh.vertices[at + 1u], mesh.vertices[at + 2u]);
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pass.vertex_count) {
        return;
    }
    vec3 in_position = read_vec3(pass.in_floats * i);
    vec3 in_outline_normal = read_vec3(pass.in_floats * i + 3u);
    pushed.positions[i] = outline_position(in_position, in_outline_normal);
}
