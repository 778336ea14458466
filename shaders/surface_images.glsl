// What the per-pixel lighting pass reads: the surface images surface.frag wrote (surface.glsl).
layout(set = 2, binding = 0, rgba32f) uniform readonly image2D surface_positions;
layout(set = 2, binding = 1, rgba32f) uniform readonly image2D surface_normals;

// The surface at this pixel, if it is the part this pass lights: P and N as fragment_lit.frag
// has them. Other parts' pixels and the background are left alone.
bool surface_here(out vec3 P, out vec3 N) {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec4 position = imageLoad(surface_positions, pixel);
    if (position.w != float(part.tag)) {
        return false;
    }
    P = position.xyz;
    N = imageLoad(surface_normals, pixel).xyz;
    return true;
}
