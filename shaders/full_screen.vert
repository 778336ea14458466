// One triangle that covers the whole image, for the per-pixel lighting pass: vertices 0, 1 and 2
// at clip-space (-1, -1), (3, -1) and (-1, 3). No vertex buffer; every pixel is covered once,
// in whole 2x2 quads, so the lighting runs once per pixel.
void main() {
    vec2 corner = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2));
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
}
