// Gouraud shading's step at a vertex: the Phong model applied there. Shared by the vertex shader
// (vertex_lit.vert) and the compute pass that lights every vertex once before the draw
// (vertex_lighting.comp). Include after lighting.glsl.

// OpenGL's fixed-function pipeline clamped each vertex shade to [0, 1]; vkshade does so on request.
vec3 vertex_shade(vec3 P, vec3 N) {
    vec3 shade = phong_illumination(P, N);
    if (object.clamp_vertex_shades != 0) {
        shade = clamp(shade, vec3(0.0), vec3(1.0));
    }
    return shade;
}
