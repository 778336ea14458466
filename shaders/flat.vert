// Flat shading ("Flat Shading": "we set a single normal for each triangle"). Every vertex of a
// triangle carries the triangle's face normal and its centroid (the CPU unshared the vertices),
// so the Phong model is applied once per triangle, at the centroid, with the face normal: the
// result does not depend on which vertex is the provoking one.
#include "interface.glsl"
#include "lighting.glsl"

layout(location = 0) in vec3 in_position;    // model space
layout(location = 1) in vec3 in_face_normal; // model space, the same at all three corners
layout(location = 4) in vec3 in_centroid;    // model space, the same at all three corners

layout(location = 0) flat out vec3 v_shade;      // one shade per triangle: no interpolation
layout(location = 1) flat out vec3 v_back_shade; // two-sided objects: the back side's shade

void main() {
    vec3 P = (object.model_view * vec4(in_centroid, 1.0)).xyz;
    vec3 N = normalize(mat3(object.normal_matrix) * in_face_normal);
    v_shade = phong_illumination(P, N);
    v_back_shade = vec3(0.0);
#if WITH_TWO_SIDED
    if (object.two_sided != 0) {
        v_back_shade = phong_illumination(P, -N);
    }
#endif
    gl_Position = frame.projection * (object.model_view * vec4(in_position, 1.0));
}
