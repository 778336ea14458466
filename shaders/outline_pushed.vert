// The outline pass's vertex stage after its compute passes: each vertex arrives pushed already
// (outline_push.comp, in clip space), so this stage only passes it on.
layout(location = 0) in vec4 in_clip_position; // the hull's vertex, clip space

void main() {
    gl_Position = in_clip_position;
}
