// Never finishes: the loop runs until x reaches 1e30, which sin, cos and sqrt keep it from (a
// body long enough that lavapipe's loop limiter, 65535 rounds, still leaves minutes of work).
#include "interface.glsl"
layout(location = 0) in vec3 v_position;
layout(location = 0) out vec4 out_color;
#define STEP x = sin(x) * cos(x + 1.0) + sqrt(abs(x) + 1.0);
#define STEP8 STEP STEP STEP STEP STEP STEP STEP STEP
void main() {
    float x = v_position.x;
    while (x < 1.0e30) {
        STEP8 STEP8 STEP8 STEP8 STEP8 STEP8 STEP8 STEP8
    }
    out_color = vec4(x, 0.0, 0.0, 1.0);
}
