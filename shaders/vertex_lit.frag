// Gouraud shading, the fragment half: the interpolated vertex shade is the colour.
// No lighting happens here; that is the whole point (and the whole problem) of Gouraud shading.
layout(location = 0) in vec3 v_shade;

layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(v_shade, 1.0);
}
