// The outline pass's vertex stage: each vertex of the inverted hull pushed outwards
// (outline.glsl). vkshade runs this stage for multisampled images; otherwise the push is done
// once per vertex in a compute pass (outline_push.comp) and the draw keeps only the triangles
// that can show (outline_cull.comp, outline_pushed.vert): the same image.
#include "interface.glsl"
#include "outline.glsl"

layout(location = 0) in vec3 in_position;       // model space
layout(location = 5) in vec3 in_outline_normal; // model space, smoothed over welded vertices

void main() {
    gl_Position = outline_position(in_position, in_outline_normal);
}
