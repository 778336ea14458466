// The per-pixel lighting path ("light each covered pixel once"): the first pass draws every
// object into two float images instead of lighting it; the second lights each pixel once from
// them. Which part of the scene covers a pixel is its tag, pushed with each draw.
//
// set 2 of the lighting pass: the images the first pass wrote.
//   surface_positions: xyz = the view-space position P, w = the tag of the part seen there
//                      (0: no surface, the background)
//   surface_normals:   xyz = the unit normal N, as lit (turned for the back of two-sided objects)

layout(push_constant) uniform Part {
    uint tag; // 1, 2, ...: which part a pass draws or lights
} part;
