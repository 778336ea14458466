//! The outline's inverted hull before its draw (single-sampled frames): every vertex pushed once
//! in a compute pass (`shaders/outline_push.comp`, run with the frame's other compute passes, as
//! a [`Prelight`](super::prelight::Prelight)), then, between the object's draw and the outline's,
//! the triangles that can show chosen against the depth drawn so far
//! (`shaders/outline_depth_tiles.comp`, `shaders/outline_cull.comp`) and packed for an indirect
//! draw (`shaders/outline_pack.comp`). Without them lavapipe would push every vertex on its one
//! geometry thread and set up, bin and depth-test every triangle of the hull, although only those
//! around the silhouette change a pixel.

use std::sync::Arc;

use crate::gpu::{
    Access, Attachments, Buffer, DescriptorSet, Device, Dispatch, Draw, GpuError, Indices,
    Pipeline, Step,
};

use super::RenderOptions;

/// The triangles one invocation of the culling pass tests (`RUN` in `outline_cull.comp` and
/// `outline_pack.comp`).
pub(crate) const RUN: u32 = 64;

/// The culling pass's workgroup size (`local_size_x` of `outline_cull.comp`).
const GROUP: u32 = 64;

/// The pixels along each side of a tile of the depth copy (`TILE` in
/// `shaders/outline_depth_tiles.comp` and `shaders/outline_cull.comp`).
pub(crate) const DEPTH_TILE: u32 = 8;

/// Bytes of the passes' push constants: the triangle count, the winding of the front and the
/// rasterizer's snapping.
pub(crate) const CULL_PUSH_BYTES: u32 = 12;

/// The storage buffers of the passes' set: the pushed vertices, the hull's indices, `chosen`,
/// `counts`, `kept`, `command`, the frame's depth copy and its tiles' farthest depths.
pub(crate) const CULL_STORAGE_BUFFERS: u32 = 8;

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

/// The tiles of [`DEPTH_TILE`] × [`DEPTH_TILE`] pixels of a `width` × `height` frame.
fn tiles(width: u32, height: u32) -> u32 {
    width.div_ceil(DEPTH_TILE) * height.div_ceil(DEPTH_TILE)
}

/// Bytes of a frame's depth copy and its tiles' farthest depths.
pub(crate) fn depth_copy_bytes(width: u32, height: u32) -> u64 {
    let pixels = u64::from(width) * u64::from(height);
    (pixels + u64::from(tiles(width, height))) * 4
}

/// A frame's copy of its depth, which the culling passes read, and the farthest depth of each
/// of its tiles, which the first of them writes: one per frame, shared by its outlines.
pub(crate) struct DepthCopy {
    pub copy: Buffer,
    pub tiles: Buffer,
    /// How many tiles.
    pub count: u32,
}

impl DepthCopy {
    pub fn new(device: &Arc<Device>, width: u32, height: u32) -> Result<DepthCopy, GpuError> {
        let pixels = width as usize * height as usize;
        let count = tiles(width, height);
        Ok(DepthCopy {
            copy: Buffer::depth_copy(device, 4 * pixels)?,
            tiles: Buffer::depth_copy(device, 4 * count as usize)?,
            count,
        })
    }
}

/// An outline draw's culling and packing passes: what they read and write, and what they run.
pub(crate) struct OutlineCull {
    /// The pushed vertices, the hull's indices, `chosen`, `counts`, `kept`, `command`, the
    /// frame's depth copy and its tiles' farthest depths (storage buffers).
    pub set: DescriptorSet,
    /// `outline_depth_tiles.comp`, `outline_cull.comp` and `outline_pack.comp`.
    pub tiles: Arc<Pipeline>,
    pub cull: Arc<Pipeline>,
    pub pack: Arc<Pipeline>,
    /// Each run's kept triangles, at the start of the run's place (as many as the hull's).
    pub chosen: Buffer,
    /// How many triangles each run keeps.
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
    pub fn push_constants(&self) -> Vec<u8> {
        let words = [
            self.triangle_count,
            u32::from(self.front_is_clockwise),
            self.snap.to_bits(),
        ];
        bytemuck::cast_slice(&words).to_vec()
    }

    /// The steps that draw the hull: the depth drawn so far copied, its tiles' farthest depths
    /// found, the triangles that can show chosen (against the depth, from the pushed vertices
    /// and the hull's indices) and packed, then the indirect draw of the packed ones. `sets`:
    /// the frame's and the object's sets.
    pub fn steps<'a>(
        &'a self,
        draw: Draw<'a>,
        depth: &'a DepthCopy,
        pushed: &'a Buffer,
        hull: &'a Buffer,
        sets: [&'a DescriptorSet; 2],
    ) -> [Step<'a>; 5] {
        use Access::{Read, Write};
        let pass = |pipeline, groups, buffers| {
            Step::Dispatch(Dispatch {
                pipeline,
                sets: vec![sets[0], sets[1], &self.set],
                push_constants: self.push_constants(),
                groups,
                buffers,
                reads_surfaces: false,
            })
        };
        let copy = &depth.copy;
        [
            Step::CopyDepth(copy),
            pass(
                &self.tiles,
                depth.count.div_ceil(GROUP),
                vec![(copy, Read), (&depth.tiles, Write)],
            ),
            pass(
                &self.cull,
                Self::runs(self.triangle_count) / GROUP,
                vec![
                    (pushed, Read),
                    (hull, Read),
                    (copy, Read),
                    (&depth.tiles, Read),
                    (&self.chosen, Write),
                    (&self.counts, Write),
                ],
            ),
            // One workgroup packs every run.
            pass(
                &self.pack,
                1,
                vec![
                    (&self.chosen, Read),
                    (&self.counts, Read),
                    (&self.kept, Write),
                    (&self.command, Write),
                ],
            ),
            Step::Draw(Draw {
                into: Attachments::Colors,
                indices: Indices::Indirect {
                    buffer: &self.kept,
                    command: &self.command,
                },
                ..draw
            }),
        ]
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
