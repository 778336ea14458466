// The depth drawn so far, coarsely: for each block of TILE x TILE pixels, the farthest depth in
// it (reversed-Z: the smallest). outline_cull.comp reads these for the hull's larger triangles: a
// triangle nearer to the eye than nothing in a block (all of it farther than the block's
// farthest depth) has no fragment there that passes the depth test, and one block read stands
// for up to TILE x TILE pixels.
#include "interface.glsl"
#include "passes.glsl"

layout(local_size_x = OUTLINE_TILES_GROUP) in;

// The pixels of one block along each side (DEPTH_TILE, passes.glsl; outline_cull.comp's too).
#define TILE DEPTH_TILE

// The depth drawn so far, copied: one float per pixel, row after row from the top.
layout(set = 2, binding = OUTLINE_DEPTH_BINDING) readonly buffer Depth {
    float at[];
} depth;

// Each block's farthest depth, block rows from the top, ceil(width / TILE) blocks a row.
layout(set = 2, binding = OUTLINE_TILES_BINDING) buffer Tiles {
    float farthest[];
} tiles;

// The farthest depth among the pixels of block (bx, by) that lie in the image.
float farthest_in_block(ivec2 block, ivec2 size) {
    ivec2 first = block * TILE;
    ivec2 last = min(first + TILE, size) - 1;
    float farthest = 1.0;
    for (int y = first.y; y <= last.y; y++) {
        for (int x = first.x; x <= last.x; x++) {
            farthest = min(farthest, depth.at[y * size.x + x]);
        }
    }
    return farthest;
}

void main() {
    ivec2 size = ivec2(frame.viewport);
    ivec2 blocks = (size + TILE - 1) / TILE;
    int i = int(gl_GlobalInvocationID.x);
    if (i >= blocks.x * blocks.y) {
        return;
    }
    tiles.farthest[i] = farthest_in_block(ivec2(i % blocks.x, i / blocks.x), size);
}
