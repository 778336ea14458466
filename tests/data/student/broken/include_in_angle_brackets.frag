// Includes: a file name in angle brackets (C's system headers), not double quotes.
#include <interface.glsl>

layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(1.0);
}
