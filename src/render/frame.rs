//! A prepared frame: everything one scene needs on the GPU, drawn again and again (a turntable
//! points it at a new camera each time), and read back as images.

use std::sync::Arc;

use glam::{DMat4, DVec3};

use crate::gpu::{Buffer, DescriptorSet, Device, OffscreenTargets, Pipeline};
use crate::image::{FloatImage, Rendered, Srgb8Image};
use crate::mesh::Bounds;
use crate::scene::{Camera, Region, beyond_near_plane};
use crate::shading::Light;
use crate::shading::features::FrameLights;
use crate::shading::uniforms::{FrameBlock, ObjectBlock};

use super::outline::{DepthCopy, OutlineCull};
use super::per_pixel::PartLighting;
use super::prelight::Prelight;
use super::variant::light_order;
use super::{AovImages, Frame, RenderOptions, TargetFormat};

/// What one draw needs on the GPU during a frame.
pub(crate) struct PartResources {
    pub vertices: Buffer,
    pub indices: Buffer,
    pub index_count: u32,
    /// The `Object` and `Material` blocks.
    pub uniforms: [Buffer; 2],
    pub set: DescriptorSet,
    pub pipeline: Arc<Pipeline>,
    /// For a prelit Gouraud draw, the compute pass that lights its vertices (for a pushed
    /// outline, the one that pushes them).
    pub prelight: Option<Prelight>,
    /// For a pushed outline, the pass that chooses the triangles it draws.
    pub cull: Option<OutlineCull>,
    /// For a part lit per pixel, its lighting pass (its draw writes the surface).
    pub lighting: Option<PartLighting>,
    /// The object's `Object` block and model matrix, to redo its model-view for a new camera.
    pub block: ObjectBlock,
    pub model: DMat4,
    /// For a draw whose back faces are culled: the mesh's bounds, to check that a new camera
    /// still sees it from outside.
    pub culled_bounds: Option<Bounds>,
    /// The mesh's bounds (`None`: no vertex).
    pub bounds: Option<Bounds>,
}

/// Everything one scene needs on the GPU, ready to be drawn again and again (see
/// [`Renderer::prepare`](super::Renderer::prepare)). It holds what it draws with (pipelines,
/// buffers, descriptor sets), so any renderer of its device can draw it.
pub struct PreparedFrame {
    pub(crate) parts: Vec<PartResources>,
    pub(crate) frame_set: DescriptorSet,
    pub(crate) targets: OffscreenTargets,
    /// The copy of the depth that culled outlines' passes read, if the frame has any.
    pub(crate) depth_copy: Option<DepthCopy>,
    /// The surface images, for the lighting passes of the parts lit per pixel.
    pub(crate) surface_set: Option<DescriptorSet>,
    pub(crate) frame_buffer: Buffer,
    pub(crate) options: RenderOptions,
    /// The scene's lights (world space) and ambient, to redo the frame's uniforms for a camera.
    pub(crate) lights: Vec<Light>,
    pub(crate) ambient: DVec3,
    /// Vertex data depends on the camera (vertex colours are lit in view space on the CPU).
    pub(crate) view_dependent_vertices: bool,
    /// The tile of the full image this frame renders, if it renders one.
    pub(crate) region: Option<Region>,
    /// The camera, and its view and the frame's projection as its uniforms have them.
    pub(crate) camera: Camera,
    pub(crate) view: DMat4,
    pub(crate) projection: DMat4,
    pub(crate) device: Arc<Device>,
}

impl PreparedFrame {
    /// Points the frame's camera at `camera` (same image size), rewriting only the uniforms:
    /// the projection, the lights in view space and each object's model-view and normal matrices.
    /// Returns false, changing nothing, when the frame must be prepared again instead: its
    /// vertex colours were lit for the old camera, or the new camera could see the inside of a
    /// mesh whose back faces were culled.
    pub fn set_camera(&mut self, camera: &Camera) -> bool {
        let view = camera.view();
        // Culling stays right only while every culled mesh is still wholly beyond the near plane.
        let culling_holds = self.parts.iter().all(|part| {
            part.culled_bounds
                .is_none_or(|b| beyond_near_plane(b, &(view * part.model), camera.near))
        });
        if self.view_dependent_vertices || !culling_holds {
            return false;
        }
        self.camera = *camera;
        self.write_frame_block();
        for part in &mut self.parts {
            let model_view = view * part.model;
            let fresh = ObjectBlock::new(&model_view, false, false, 0);
            let block = ObjectBlock {
                model_view: fresh.model_view,
                normal_matrix: fresh.normal_matrix,
                ..part.block
            };
            part.uniforms[0].write(0, bytemuck::bytes_of(&block));
        }
        true
    }

    /// Points the frame at another tile of the same size of the same image, rewriting only the
    /// frame's uniforms (the tile's projection): the meshes, pipelines, sets and attachments
    /// serve every tile of that size. Returns false, changing nothing, when the tile's size
    /// differs or the frame is not a tile's (it must then be prepared for the tile).
    pub fn set_region(&mut self, region: Region) -> bool {
        let same_size = self.region.is_some_and(|r| {
            (r.width, r.height, r.full_width, r.full_height)
                == (
                    region.width,
                    region.height,
                    region.full_width,
                    region.full_height,
                )
        });
        if same_size {
            self.region = Some(region);
            self.write_frame_block();
        }
        same_size
    }

    /// The frame's uniforms from its camera and region: the projection, the ambient, the lights
    /// in view space, the image's size.
    fn write_frame_block(&mut self) {
        let camera = &self.camera;
        let view = camera.view();
        let (width, height) = (self.targets.width(), self.targets.height());
        let projection = camera.frame_projection(width, height, self.region);
        (self.view, self.projection) = (view, projection);
        let lights = FrameLights::new(&self.lights, &view, light_order(self.options));
        let block = FrameBlock::new(
            &projection,
            self.ambient,
            &lights.lights,
            camera.is_orthographic(),
            [width, height],
        );
        self.frame_buffer.write(0, bytemuck::bytes_of(&block));
    }

    /// The pixels `part` may cover, where its box on screen is bounded
    /// ([`per_pixel::screen_area`](super::per_pixel::screen_area)).
    pub(crate) fn screen_area(&self, part: &PartResources) -> Option<[u32; 4]> {
        let model_view_projection = self.projection * self.view * part.model;
        let (width, height) = (self.targets.width(), self.targets.height());
        super::per_pixel::screen_area(part.bounds?, &model_view_projection, width, height)
    }

    /// The pixels of the last [`Renderer::draw`](super::Renderer::draw) of this frame.
    pub fn read(&self) -> Frame {
        let (width, height) = (self.targets.width(), self.targets.height());
        let color_bytes = self.targets.read(0);
        let color = match self.options.format {
            TargetFormat::Srgb8 => Rendered::Srgb8(Srgb8Image {
                width,
                height,
                pixels: bytemuck::cast_slice::<u8, [u8; 4]>(color_bytes).to_vec(),
            }),
            TargetFormat::Float32 => Rendered::Float(float_image(width, height, color_bytes)),
        };
        let aovs = self.options.aovs.then(|| {
            let image = |i: usize| float_image(width, height, self.targets.read(i));
            AovImages {
                position: image(1),
                normal: image(2),
                emission: image(3),
                ambient: image(4),
                diffuse: image(5),
                specular: image(6),
                cosines: image(7),
            }
        });
        Frame { color, aovs }
    }
}

fn float_image(width: u32, height: u32, bytes: &[u8]) -> FloatImage {
    FloatImage {
        width,
        height,
        pixels: bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(bytes),
    }
}
