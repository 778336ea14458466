// Flat shading, lit before the draw ("Flat Shading": "we set a single normal for each
// triangle"): the Phong model once per triangle, at its centroid, with its face normal, in a
// compute pass. The shade is written into the triangle's first vertex, which is the first vertex
// of no other triangle (src/mesh/normals.rs, `flat_faces`); the draw's flat varyings give every
// fragment the first vertex's value (flat_faces.vert, flat.frag).
// Why: flat.vert lights every triangle three times, in a draw whose corners cannot be shared (a
// corner shared by several triangles cannot carry each one's shade); here each triangle is lit
// once, on every core, and the draw keeps about one vertex per triangle.
#include "interface.glsl"
#include "lighting.glsl"
#include "passes.glsl"

layout(local_size_x = PRELIGHT_GROUP) in;

// Per triangle, in the draw's order: its centroid and its face normal (model space).
layout(set = 2, binding = PRELIGHT_IN_BINDING) readonly buffer Faces {
    float faces[];
} mesh;

// The draw's vertices (src/mesh/layout.rs: Shaded, or ShadedTwoSided): a position, then the
// shade and, for two-sided variants, the back side's shade, which this pass writes. Vertex t is
// triangle t's first.
layout(set = 2, binding = PRELIGHT_OUT_BINDING) buffer Shaded {
    float shaded[];
} lit;

// How many triangles, the floats of one triangle in (6) and of one vertex out.
layout(push_constant) uniform Pass {
    uint face_count;
    uint in_floats;
    uint out_floats;
} pass;

vec3 read_vec3(uint at) {
    return vec3(mesh.faces[at], mesh.faces[at + 1u], mesh.faces[at + 2u]);
}

void write_vec3(uint at, vec3 v) {
    lit.shaded[at] = v.x;
    lit.shaded[at + 1u] = v.y;
    lit.shaded[at + 2u] = v.z;
}

void main() {
    uint t = gl_GlobalInvocationID.x;
    if (t >= pass.face_count) {
        return;
    }
    vec3 face_centroid = read_vec3(pass.in_floats * t);
    vec3 face_normal = read_vec3(pass.in_floats * t + 3u);
    vec3 P = (object.model_view * vec4(face_centroid, 1.0)).xyz;
    vec3 N = normalize(mat3(object.normal_matrix) * face_normal);
    uint stride = pass.out_floats;
    write_vec3(stride * t + 3u, phong_illumination(P, N)); // after the position
#if WITH_TWO_SIDED
    vec3 back = vec3(0.0);
    if (object.two_sided != 0) {
        back = phong_illumination(P, -N); // the back side faces the other way
    }
    write_vec3(stride * t + 6u, back);
#endif
}
