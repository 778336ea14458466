//! The outline's inverted hull before its draw (single-sampled frames): every vertex pushed once
//! in a compute pass (`shaders/outline_push.comp`, run with the frame's other compute passes, as
//! a [`Prelight`](super::prelight::Prelight)), then, between the object's draw and the outline's,
//! the triangles that can show chosen against the depth drawn so far
//! (`shaders/outline_depth_tiles.comp`, `shaders/outline_cull.comp`) and packed for an indirect
//! draw (`shaders/outline_pack.comp`). Without them lavapipe would push every vertex on its one
//! geometry thread and set up, bin and depth-test every triangle of the hull, although only those
//! around the silhouette change a pixel.

use std::sync::Arc;

use crate::gpu::{Buffer, CulledIndices, DescriptorSet, Dispatch, Pipeline};

use super::RenderOptions;

/// The triangles one invocation of the culling pass tests (shared with the shaders).
pub(crate) use crate::shader_constants::OUTLINE_CULL_RUN as RUN;

/// The culling pass's workgroup size.
use crate::shader_constants::OUTLINE_CULL_GROUP as GROUP;

/// The depth-tiles pass's workgroup size.
use crate::shader_constants::OUTLINE_TILES_GROUP;

/// Bytes of the passes' push constants: the triangle count, the winding of the front and the
/// rasterizer's snapping.
pub(crate) use crate::shader_constants::OUTLINE_PUSH_BYTES as CULL_PUSH_BYTES;

/// The storage buffers of the passes' set, in binding order: the pushed vertices, the hull's
/// indices, `chosen`, `counts`, `kept`, `command`, the frame's depth copy and its blocks'
/// farthest depths (`OUTLINE_*_BINDING` in `shader_constants`).
pub(crate) use crate::shader_constants::OUTLINE_STORAGE_BUFFERS as CULL_STORAGE_BUFFERS;

const _: () = assert!(size_of::<[u32; 3]>() == CULL_PUSH_BYTES as usize);

/// How far the rasterizer may move a vertex, in pixels, allowing twice its rounding: it snaps
/// window coordinates to 1 / 2^`sub_pixel_precision_bits` of a pixel (8 bits on lavapipe: 1/256);
/// never less than lavapipe's, more on a device that snaps more coarsely.
pub(crate) fn snap(sub_pixel_precision_bits: u32) -> f32 {
    let bits = sub_pixel_precision_bits.clamp(1, 8);
    1.0 / (1u32 << bits) as f32
}

/// Whether an outline's hull is pushed and culled in compute passes rather than in the vertex
/// shader: in single-sampled images, unless `options` ask for the vertex shader
/// (`--outline-vertex-shader`). Multisampled images keep the vertex shader: the culling reads a
/// copy of the depth, and a multisampled image cannot be copied into a buffer.
pub(crate) fn is_culled(samples: u32, options: RenderOptions) -> bool {
    samples == 1 && !options.outline_vertex_shader
}

/// An outline draw's culling and packing passes: what they read and write, and what they run.
pub(crate) struct OutlineCull {
    /// The pushed vertices, the hull's indices, `chosen`, `counts`, `kept`, `command`, the
    /// frame's depth copy and its blocks' farthest depths (storage buffers).
    pub set: DescriptorSet,
    /// `outline_depth_tiles.comp`, `outline_cull.comp` and `outline_pack.comp`.
    pub tiles: Arc<Pipeline>,
    /// The blocks of the depth copy (`outline_depth_tiles.comp` runs one invocation each).
    pub blocks: u32,
    pub cull: Arc<Pipeline>,
    pub pack: Arc<Pipeline>,
    /// Each run's kept triangles, at the start of the run's place (as many as the hull's).
    #[expect(dead_code, reason = "kept alive for the descriptor set")]
    pub chosen: Buffer,
    /// How many triangles each run keeps.
    #[expect(dead_code, reason = "kept alive for the descriptor set")]
    pub counts: Buffer,
    /// The indices of the triangles that can show, packed (as many as the hull's at most).
    pub kept: Buffer,
    /// The draw's `VkDrawIndexedIndirectCommand`: the number of kept indices.
    pub command: Buffer,
    pub triangle_count: u32,
    /// Whether the hull's front faces wind clockwise on screen (a mirroring transform).
    pub front_is_clockwise: bool,
    /// How far (in pixels) the rasterizer may move a vertex from where the culling pass computes
    /// it, with a margin ([`snap`]).
    pub snap: f32,
}

impl OutlineCull {
    /// The runs of [`RUN`] triangles the culling pass tests, one per invocation: whole
    /// workgroups (the last runs may be short, or empty).
    pub fn runs(triangle_count: u32) -> u32 {
        triangle_count.div_ceil(RUN * GROUP) * GROUP
    }

    /// The passes' push constants: the triangle count, the winding of the front and the
    /// snapping.
    pub fn push_constants(&self) -> [u8; CULL_PUSH_BYTES as usize] {
        let words = [
            self.triangle_count,
            u32::from(self.front_is_clockwise),
            self.snap.to_bits(),
        ];
        let mut bytes = [0u8; CULL_PUSH_BYTES as usize];
        bytes.copy_from_slice(bytemuck::cast_slice(&words));
        bytes
    }

    /// The draw's indices, chosen and packed by the passes with the frame's and the object's
    /// uniforms.
    pub fn indices<'a>(
        &'a self,
        sets: &'a [&'a DescriptorSet],
        push: &'a [u8],
    ) -> CulledIndices<'a> {
        let pass = |pipeline, groups| Dispatch {
            pipeline,
            sets,
            push_constants: push,
            groups,
        };
        CulledIndices {
            passes: [
                pass(&self.tiles, self.blocks.div_ceil(OUTLINE_TILES_GROUP)),
                pass(&self.cull, Self::runs(self.triangle_count) / GROUP),
                // One workgroup packs every run.
                pass(&self.pack, 1),
            ],
            indices: &self.kept,
            command: &self.command,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_snapping_margin_is_lavapipes_or_coarser() {
        assert_eq!(snap(8), 1.0 / 256.0);
        assert_eq!(snap(12), 1.0 / 256.0);
        assert_eq!(snap(4), 1.0 / 16.0);
        assert_eq!(snap(0), 0.5);
    }

    #[test]
    fn runs_fill_whole_workgroups_and_cover_every_triangle() {
        for triangles in [0, 1, 64, 4095, 4096, 4097, 327_680] {
            let runs = OutlineCull::runs(triangles);
            assert_eq!(runs % GROUP, 0);
            assert!(runs * RUN >= triangles);
        }
    }
}
