// Includes: the blocks used without #include "interface.glsl".
layout(location = 0) in vec3 v_position;
layout(location = 1) in vec3 v_normal;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(material.kd.rgb * max(normalize(v_normal).z, 0.0), 1.0);
}
