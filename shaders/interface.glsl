// vkshade's shader interface: the uniform blocks every pipeline reads.
// Written down in docs/shader-interface.md and stable: students' shaders build on it.
// All positions and directions are in VIEW space (camera at the origin, looking down -z).

// The numbers the Rust side shares, one definition each in src/shader_constants.rs, from which
// build.rs writes this built-in header: MAX_LIGHTS (16), the light kinds (Light.kind:
// LIGHT_DIRECTIONAL 0, LIGHT_POINT 1, LIGHT_SPOT 2), the specular models
// (Material.specular_model: SPECULAR_PHONG 0, SPECULAR_BLINN 1), and lighting.glsl's
// MIN_LIGHT_DISTANCE and MIN_ATTENUATION_DENOMINATOR.
#include "constants.glsl"

struct Light {
    vec4 position;    // xyz: where a point or spot light is
    vec4 direction;   // xyz: unit direction the light travels (directional, spot)
    vec4 intensity;   // rgb: I_l
    vec4 attenuation; // xyz: c, l, q of f_rad_atten = 1 / (c + l d + q d^2)
    vec4 spot;        // x: cos(cutoff), y: cos(inner edge), z: spot exponent
    int kind;         // LIGHT_DIRECTIONAL, LIGHT_POINT or LIGHT_SPOT
};

// set 0: what the whole frame shares.
layout(set = 0, binding = 0) uniform Frame {
    mat4 projection;   // view space -> clip space (reversed-Z)
    vec4 ambient;      // rgb: I_a
    int light_count;   // lights[0 .. light_count) are on
    int orthographic;  // 1: an orthographic camera, the eye infinitely far along +z
    vec2 viewport;     // the image's width and height in pixels
    Light lights[MAX_LIGHTS];
} frame;

// set 1: one object.
layout(set = 1, binding = 0) uniform Object {
    mat4 model_view;       // model space -> view space
    mat4 normal_matrix;    // inverse transpose of model_view (its upper 3x3 is used)
    int clamp_vertex_shades; // 1: clamp each vertex shade to [0, 1] (OpenGL fixed function)
    int two_sided;           // 1: light back faces with the flipped normal
    int id;                  // the object's index in the scene (for the object-id image)
    float outline_width;     // silhouette outline width in pixels (the outline pass)
    vec4 outline_color;      // rgb: the outline's colour
} object;

layout(set = 1, binding = 1) uniform Material {
    vec4 ka;         // rgb: ambient reflectance k_a
    vec4 kd;         // rgb: diffuse reflectance k_d
    vec4 ks;         // rgb: specular reflectance k_s
    vec4 emission;   // rgb: I_emit
    float shininess; // n
    int specular_model; // SPECULAR_PHONG (R.V) or SPECULAR_BLINN (N.H)
    vec4 toon_dark;      // toon shading: rgb of the dark tone
    vec4 toon_light;     // toon shading: rgb of the light tone
    vec4 toon_highlight; // toon shading: rgb of the highlight
    vec4 toon_thresholds; // toon shading: x on the diffuse amount, y on the highlight amount
} material;
