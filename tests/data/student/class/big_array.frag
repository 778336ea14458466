// Compiles for minutes on lavapipe: a private array of 100000 floats (pipeline creation, not
// the draw, takes the time).
#include "interface.glsl"
layout(location = 0) in vec3 v_position;
layout(location = 0) out vec4 out_color;
float big[100000];
void main() {
    for (int i = 0; i < 100000; i++) {
        big[i] = v_position.x * float(i);
    }
    out_color = vec4(big[int(abs(v_position.y) * 1000.0)], 0.0, 0.0, 1.0);
}
