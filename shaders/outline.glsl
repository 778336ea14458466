// The silhouette outline of toon shading ("At Silhouette: Black line"), by the inverted hull:
// the mesh is drawn a second time with its front faces culled, each vertex pushed outwards along
// its smoothed normal by a fixed number of pixels. The back faces of this slightly larger hull
// show only around the silhouette, where they peek out from behind the object.
//
// The push is done in clip space, scaled by w, so the outline is `outline_width` pixels wide
// wherever the object is (as three.js's OutlineEffect keeps it constant on screen). The normals
// are averaged over welded positions even where the shading normals are split (a cube's hard
// edges), so the hull has no gaps.
//
// Shared by outline.vert (the push in the draw's vertex shader) and outline_push.comp (the same
// push, once per vertex, in a compute pass before the draw).

// The hull's vertex: the mesh's vertex (model space) pushed outwards along its smoothed normal,
// in clip space.
vec4 outline_position(vec3 in_position, vec3 in_outline_normal) {
    vec4 P = object.model_view * vec4(in_position, 1.0);
    vec3 N = normalize(mat3(object.normal_matrix) * in_outline_normal);
    vec4 clip = frame.projection * P;
    // The normal's direction on screen: how the projected point moves when P moves along N,
    // d(clip.xy / clip.w), measured in pixels (so it is right for any image shape or tile).
    vec4 moved = frame.projection * vec4(N, 0.0);
    vec2 on_screen = (moved.xy * clip.w - clip.xy * moved.w) / (clip.w * clip.w) * frame.viewport;
    float length_on_screen = length(on_screen);
    if (length_on_screen > 0.0) {
        // `outline_width` pixels along that direction; one pixel is 2 / viewport in normalized
        // device coordinates, times w in clip space.
        vec2 pixels = on_screen / length_on_screen * object.outline_width;
        clip.xy += pixels * 2.0 / frame.viewport * clip.w;
    }
    return clip;
}
