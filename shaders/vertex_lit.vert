// Gouraud shading, the vertex half ("Applying Phong Model at Vertices"):
//   1. the vertex normal comes in as an attribute (averaged on the CPU where needed),
//   2. the Phong model is applied at the vertex,
//   3. the shade leaves as a varying, which the rasterizer interpolates linearly over the triangle.
#include "interface.glsl"
#include "lighting.glsl"
#include "vertex_shade.glsl"

layout(location = 0) in vec3 in_position; // model space
layout(location = 1) in vec3 in_normal;   // model space

layout(location = 0) out vec3 v_shade;      // the vertex shade, interpolated ("smooth shading")
#if WITH_TWO_SIDED
layout(location = 1) out vec3 v_back_shade; // two-sided objects: the shade of the back side
#endif

#ifdef VKSHADE_AOV
// The per-term images (AOVs), interpolated like the shade itself.
layout(location = 2) out vec3 v_position;
layout(location = 3) out vec3 v_normal;
layout(location = 4) out vec3 v_emission;
layout(location = 5) out vec3 v_ambient;
layout(location = 6) out vec3 v_diffuse;
layout(location = 7) out vec3 v_specular;
layout(location = 8) out vec2 v_cosines;
layout(location = 9) out vec3 v_back_diffuse;
layout(location = 10) out vec3 v_back_specular;
layout(location = 11) out vec2 v_back_cosines;
#endif

void main() {
    vec4 P = object.model_view * vec4(in_position, 1.0);
    vec3 N = normalize(mat3(object.normal_matrix) * in_normal); // the normal matrix may scale
    v_shade = vertex_shade(P.xyz, N);
#if WITH_TWO_SIDED
    v_back_shade = vec3(0.0);
    if (object.two_sided != 0) {
        v_back_shade = vertex_shade(P.xyz, -N); // the back side faces the other way
    }
#endif
#ifdef VKSHADE_AOV
    PhongTerms front = phong_terms(P.xyz, N);
    PhongTerms back = phong_terms(P.xyz, -N);
    v_position = P.xyz;
    v_normal = N;
    v_emission = front.emission;
    v_ambient = front.ambient;
    v_diffuse = front.diffuse;
    v_specular = front.specular;
    v_cosines = first_light_cosines(P.xyz, N);
    v_back_diffuse = back.diffuse;
    v_back_specular = back.specular;
    v_back_cosines = first_light_cosines(P.xyz, -N);
#endif
    gl_Position = frame.projection * P;
}
