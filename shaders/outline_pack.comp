// The outline's kept triangles packed for the draw, after outline_cull.comp: that pass left, for
// each run of RUN triangles, the ones it keeps at the start of the run's place in `chosen` and
// their number in `counts`. This pass copies them one run after the other into `kept`, the
// draw's index buffer, and writes how many indices that is into the draw's parameters.
//
// It runs as one workgroup of SLICES invocations, each taking one slice of the runs: it adds up
// how many triangles the runs before its slice keep, which is where its slice starts in `kept`,
// and copies its slice's triangles there. (The sums repeat work, but there are few runs: a
// workgroup could share them, with a barrier, which naga's GLSL gives only with subgroup
// semantics that vkshade does not enable.)
#include "interface.glsl"
#include "passes.glsl"

// The triangles one invocation of outline_cull.comp tests, and its workgroup size (passes.glsl).
#define RUN OUTLINE_CULL_RUN
#define CULL_GROUP uint(OUTLINE_CULL_GROUP)
// The invocations of this pass.
#define SLICES uint(OUTLINE_PACK_SLICES)
layout(local_size_x = OUTLINE_PACK_SLICES) in;

// (OUTLINE_PUSHED_BINDING and OUTLINE_TRIANGLES_BINDING, the pushed vertices and the hull's
// triangles, are outline_cull.comp's.)

// Run r's kept triangles (three indices each), from index 3 * RUN * r on.
layout(set = 2, binding = OUTLINE_CHOSEN_BINDING) readonly buffer Chosen {
    uint indices[];
} chosen;

// How many triangles run r keeps.
layout(set = 2, binding = OUTLINE_COUNTS_BINDING) readonly buffer Counts {
    uint kept[];
} counts;

// The draw's index buffer: every kept triangle, packed.
layout(set = 2, binding = OUTLINE_KEPT_BINDING) buffer Kept {
    uint indices[];
} kept;

// The draw's parameters (VkDrawIndexedIndirectCommand): this pass writes index_count; the rest
// stay as they were made (one instance, from index 0).
layout(set = 2, binding = OUTLINE_COMMAND_BINDING) buffer Draw {
    uint index_count;
    uint instance_count;
    uint first_index;
    int vertex_offset;
    uint first_instance;
} draw;

layout(push_constant) uniform Pass {
    uint triangle_count;
    uint front_is_clockwise; // outline_cull.comp's
    float snap;              // outline_cull.comp's
} pass;

// Where the triangles kept by runs [0, end) go in `kept`: after all those kept before.
uint triangles_before(uint end) {
    uint sum = 0u;
    for (uint r = 0u; r < end; r++) {
        sum += counts.kept[r];
    }
    return sum;
}

void main() {
    uint slice = gl_LocalInvocationIndex;
    // outline_cull.comp's runs: RUN triangles for each of its invocations, in whole workgroups.
    uint runs = (pass.triangle_count + RUN * CULL_GROUP - 1u) / (RUN * CULL_GROUP) * CULL_GROUP;
    uint runs_per_slice = (runs + SLICES - 1u) / SLICES;
    uint first_run = min(slice * runs_per_slice, runs);
    uint end_run = min(first_run + runs_per_slice, runs);

    // This slice's triangles, run after run, into their place.
    uint to = 3u * triangles_before(first_run);
    for (uint r = first_run; r < end_run; r++) {
        uint from = 3u * RUN * r;
        uint n = 3u * counts.kept[r];
        for (uint i = 0u; i < n; i++) {
            kept.indices[to + i] = chosen.indices[from + i];
        }
        to += n;
    }
    // The last slice ends where the last kept triangle does: that many indices to draw.
    if (slice == SLICES - 1u) {
        draw.index_count = to;
    }
}
