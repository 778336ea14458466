// The outline pass's triangles that can show, chosen before the draw (after outline_push.comp
// has pushed every vertex, and after the object itself has been drawn). The inverted hull
// (outline.glsl) shows only where its back faces peek out around the silhouette: all of its
// front faces, and every back face that lies behind the object at each pixel it could cover,
// change no pixel. The rasterizer would find that out too, triangle by triangle and pixel by
// pixel; on a CPU rasterizer (lavapipe) that costs about as much as drawing the object again,
// on one thread. This pass tests each triangle once, on every core, against the depth the
// object left (each pixel's, and each block's farthest: outline_depth_tiles.comp);
// outline_pack.comp then packs the triangles kept into the draw's index buffer and writes their
// number for the draw (an indirect draw).
//
// Every test errs on the side of keeping a triangle (the rasterizer then decides as before), so
// the image is the same: a triangle is left out only when it certainly faces the eye, or when
// every pixel it could touch already holds something nearer than all of it (its fragments would
// fail the depth test).
//
// Each invocation tests one run of RUN triangles and writes those it keeps, in
// order, at the start of the run's own place in `chosen`, and how many in `counts`. (With
// atomic additions every invocation could append to one list; vkshade's shader compiler, naga,
// does not offer them in GLSL, and the runs need none.)
#include "interface.glsl"
#include "passes.glsl"

// The invocations of a workgroup, and the triangles one invocation tests (passes.glsl;
// outline_pack.comp uses the same numbers).
#define GROUP uint(OUTLINE_CULL_GROUP)
#define RUN OUTLINE_CULL_RUN
layout(local_size_x = OUTLINE_CULL_GROUP) in;

// The hull's vertices, pushed (outline_push.comp), in clip space.
layout(set = 2, binding = OUTLINE_PUSHED_BINDING) readonly buffer Pushed {
    vec4 positions[];
} pushed;

// The hull's triangles: three vertex indices each.
layout(set = 2, binding = OUTLINE_TRIANGLES_BINDING) readonly buffer Triangles {
    uint indices[];
} mesh;

// Run r's kept triangles (three indices each), from index 3 * RUN * r on. (Workgroup g's runs
// hold triangles RUN * 64 * g to RUN * 64 * (g + 1), see main.)
layout(set = 2, binding = OUTLINE_CHOSEN_BINDING) buffer Chosen {
    uint indices[];
} chosen;

// How many triangles run r keeps.
layout(set = 2, binding = OUTLINE_COUNTS_BINDING) buffer Counts {
    uint kept[];
} counts;

// (OUTLINE_KEPT_BINDING and OUTLINE_COMMAND_BINDING, the draw's index buffer and parameters,
// are outline_pack.comp's.)

// The depth the frame's draws so far have left, copied (reversed-Z: nearer is larger, 0 is
// empty): one float per pixel, row after row from the top.
layout(set = 2, binding = OUTLINE_DEPTH_BINDING) readonly buffer Depth {
    float at[];
} depth;

// The farthest depth of each block of TILE x TILE pixels (outline_depth_tiles.comp), block rows
// from the top, ceil(width / TILE) blocks a row.
layout(set = 2, binding = OUTLINE_TILES_BINDING) readonly buffer Tiles {
    float farthest[];
} tiles;

layout(push_constant) uniform Pass {
    uint triangle_count;
    uint front_is_clockwise; // 1: clockwise triangles face the eye (a mirroring transform)
    // How far the rasterizer may place a vertex from where it is computed here: it snaps window
    // coordinates to a grid (of 1/256 pixel on lavapipe, so by at most 1/512); this allows twice
    // that (src/render/outline.rs, `snap`).
    float snap;
} pass;

// The most pixels tested one by one for a triangle; for larger ones, the blocks of TILE x TILE
// pixels (outline_depth_tiles.comp), at most MAX_TESTED_TILES of them.
#define MAX_TESTED_PIXELS 16
#define TILE DEPTH_TILE
#define MAX_TESTED_TILES 16

// Where a clip-space position lands in the image: x right and y down in pixels, z the depth
// (Vulkan's viewport transform, minDepth 0, maxDepth 1).
vec3 window_position(vec4 clip) {
    vec3 ndc = clip.xyz / clip.w;
    return vec3((ndc.xy * 0.5 + 0.5) * frame.viewport, ndc.z);
}

// Whether the rasterizer could clip the vertex (behind the eye, or nearer than the near plane or
// beyond the far one): then the triangle is kept, whatever it looks like here.
bool may_be_clipped(vec4 clip) {
    return !(clip.w > 0.0) || !(clip.z >= 0.0) || !(clip.z <= clip.w);
}

// Whether the triangle a, b, c (window positions) faces the eye by a margin larger than the
// rasterizer's snapping could change: Vulkan's signed area, positive for counter-clockwise
// triangles in the image.
bool certainly_front_facing(vec3 a, vec3 b, vec3 c) {
    float area = -0.5 * ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
    if (pass.front_is_clockwise != 0u) {
        area = -area;
    }
    float perimeter = distance(a.xy, b.xy) + distance(b.xy, c.xy) + distance(c.xy, a.xy);
    return area > 2.0 * pass.snap * perimeter + pass.snap * pass.snap;
}

// The margin by which the depth the rasterizer gives one of the triangle's fragments may exceed
// its nearest vertex's: rounding in the depth's interpolation, which grows with how steeply the
// depth changes across the image (a sliver seen edge-on is steep; one with no area is kept).
float depth_margin(vec3 a, vec3 b, vec3 c) {
    vec3 n = cross(b - a, c - a); // n.z: twice the area in pixels; the depth's slope is |n.xy| / |n.z|
    if (!(abs(n.z) > 1e-6)) {
        return 1e30; // no area to speak of: more than any depth (the triangle is kept)
    }
    float slope = length(n.xy) / abs(n.z);
    float nearest = max(max(a.z, b.z), c.z);
    float farthest = min(min(a.z, b.z), c.z);
    float image = max(frame.viewport.x, frame.viewport.y);
    return 1e-2 * (nearest - farthest) + 1e-4 * nearest + slope * (4.0 * pass.snap + 1e-4 * image) + 1e-7;
}

// Whether each pixel from `first` to `last` (inclusive) holds a depth nearer than `nearest`.
bool nearer_at_every_pixel(ivec2 first, ivec2 last, ivec2 size, float nearest) {
    for (int y = first.y; y <= last.y; y++) {
        for (int x = first.x; x <= last.x; x++) {
            if (!(depth.at[y * size.x + x] > nearest)) {
                return false; // a fragment here might pass
            }
        }
    }
    return true;
}

// Whether every pixel of the blocks from `first` to `last` (inclusive; `blocks` a row and
// column) holds a depth nearer than `nearest`: whether each block's farthest depth does.
bool nearer_in_every_tile(ivec2 first, ivec2 last, ivec2 blocks, float nearest) {
    for (int y = first.y; y <= last.y; y++) {
        for (int x = first.x; x <= last.x; x++) {
            if (!(tiles.farthest[y * blocks.x + x] > nearest)) {
                return false; // a fragment in this block might pass
            }
        }
    }
    return true;
}

// Whether every pixel the triangle could cover already holds a depth nearer than all of it, so
// that each of its fragments would fail the depth test (reversed-Z: a fragment passes only where
// it is nearer, i.e. larger). The pixels tested are those whose centres lie in its bounding box,
// widened by the snapping: each one for a small triangle (up to MAX_TESTED_PIXELS), else the
// blocks of TILE x TILE pixels that hold them, by their farthest depth (outline_depth_tiles.comp;
// up to MAX_TESTED_TILES, larger triangles are kept untested).
bool hidden(vec3 a, vec3 b, vec3 c) {
    vec2 lo = min(min(a.xy, b.xy), c.xy);
    vec2 hi = max(max(a.xy, b.xy), c.xy);
    ivec2 first = ivec2(ceil(lo - 0.5 - pass.snap));
    ivec2 last = ivec2(floor(hi - 0.5 + pass.snap));
    ivec2 size = ivec2(frame.viewport);
    first = max(first, ivec2(0));
    last = min(last, size - 1);
    if (any(lessThan(last, first))) {
        return true; // no pixel centre of the image: the rasterizer makes no fragment
    }
    float nearest = max(max(a.z, b.z), c.z) + depth_margin(a, b, c);
    ivec2 extent = last - first + 1;
    if (extent.x * extent.y <= MAX_TESTED_PIXELS) {
        return nearer_at_every_pixel(first, last, size, nearest);
    }
    ivec2 first_tile = first / TILE;
    ivec2 last_tile = last / TILE;
    ivec2 tile_extent = last_tile - first_tile + 1;
    if (tile_extent.x * tile_extent.y > MAX_TESTED_TILES) {
        return false;
    }
    return nearer_in_every_tile(first_tile, last_tile, (size + TILE - 1) / TILE, nearest);
}

// Whether triangle t of the hull could change a pixel: the rasterizer would neither cull it as
// a front face nor reject every one of its fragments by depth. When a vertex may be clipped,
// the window positions computed here do not describe what is drawn, so the triangle is kept.
bool can_show(uint t) {
    vec4 c0 = pushed.positions[mesh.indices[3u * t]];
    vec4 c1 = pushed.positions[mesh.indices[3u * t + 1u]];
    vec4 c2 = pushed.positions[mesh.indices[3u * t + 2u]];
    if (may_be_clipped(c0) || may_be_clipped(c1) || may_be_clipped(c2)) {
        return true;
    }
    vec3 a = window_position(c0);
    vec3 b = window_position(c1);
    vec3 c = window_position(c2);
    // (An if, as in main: naga would evaluate both sides of `&&`.)
    if (certainly_front_facing(a, b, c)) {
        return false;
    }
    return !hidden(a, b, c);
}

// Tests run r's triangles and writes those kept. The runs of one workgroup interleave: its
// invocation i takes the workgroup's triangles i, i + 64, i + 128, … so that invocations running
// side by side (in one SIMD instruction on a CPU) test neighbouring triangles, which take much
// the same path through the tests. (Which triangles make up a run does not matter; the draw
// changes no pixel when the triangles come in another order.)
void main() {
    uint run = gl_GlobalInvocationID.x;
    uint group_first = RUN * GROUP * gl_WorkGroupID.x;
    uint lane = gl_LocalInvocationID.x;
    uint at = 3u * RUN * run;
    uint run_start = at;
    for (uint k = 0u; k < RUN; k++) {
        uint t = group_first + k * GROUP + lane;
        // Two ifs, not `t < pass.triangle_count && can_show(t)`: naga's GLSL front end does not
        // short-circuit `&&` (both sides are evaluated), and can_show(t) past the last triangle
        // reads past the end of the hull's indices and then anywhere in the pushed vertices
        // (the validation layer's GPU-assisted mode reports it on lavapipe; SwiftShader crashes).
        if (t >= pass.triangle_count) {
            break; // t only grows with k
        }
        if (can_show(t)) {
            chosen.indices[at] = mesh.indices[3u * t];
            chosen.indices[at + 1u] = mesh.indices[3u * t + 1u];
            chosen.indices[at + 2u] = mesh.indices[3u * t + 2u];
            at += 3u;
        }
    }
    counts.kept[run] = (at - run_start) / 3u;
}
