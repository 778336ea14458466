//! Scene → everything a frame needs on the GPU: each object's parts as vertex and index buffers
//! in the layout of its pipeline, its uniforms, the frame's uniforms, descriptor sets, the
//! attachments; checked against the device before anything is allocated.

use std::sync::Arc;

use glam::{DMat4, DVec3};

use crate::gpu::{
    Buffer, Cull, DEPTH_TILE, DescriptorPool, FrontFace, OffscreenTargets, Pipeline, TargetDesc,
};
use crate::mesh::{Mesh, NormalOptions, VertexLayout};
use crate::scene::{Region, Scene};
use crate::shading::features::FrameLights;
use crate::shading::uniforms::{FrameBlock, MaterialBlock, ObjectBlock};
use crate::shading::{Material, ShadingMethod};

use super::frame::{PartResources, PreparedFrame};
use super::options::attachment_formats;
use super::outline::{self, CULL_STORAGE_BUFFERS, OutlineCull, RUN};
use super::prelight::{Prelight, vertex_colors};
use super::variant::{
    OUTLINE_CULL_SHADER, OUTLINE_PACK_SHADER, OUTLINE_PUSH_SHADER, OUTLINE_TILES_SHADER,
    PipelineKey, light_order, select,
};
use super::{RenderError, RenderOptions, Renderer};

/// A mesh's axis-aligned bounding box in model space (lowest and highest corner).
pub(crate) type Bounds = (DVec3, DVec3);

pub(crate) fn bounds(mesh: &Mesh) -> Option<Bounds> {
    let first = DVec3::from_array(mesh.positions.first()?.map(f64::from));
    Some(mesh.positions.iter().fold((first, first), |(lo, hi), p| {
        let p = DVec3::from_array(p.map(f64::from));
        (lo.min(p), hi.max(p))
    }))
}

/// Whether all of a mesh with `bounds` lies beyond the near plane (its bounding sphere, in view
/// space). Then the eye is outside it and no clipping opens it up: a closed mesh shows front
/// faces only.
pub(crate) fn beyond_near_plane(bounds: Bounds, model_view: &DMat4, near: f64) -> bool {
    let (lo, hi) = bounds;
    let centre = model_view.transform_point3((lo + hi) / 2.0);
    let scale = [model_view.x_axis, model_view.y_axis, model_view.z_axis]
        .iter()
        .map(|c| c.truncate().length())
        .fold(0.0, f64::max);
    let radius = (hi - lo).length() / 2.0 * scale;
    centre.z + radius < -near
}

/// Which faces a draw may skip without changing the image. Back faces of a closed, one-sided
/// mesh that lies beyond the near plane are always hidden behind its front faces, so they are
/// culled (`cullable`); open meshes, two-sided objects and meshes the eye may be inside draw
/// both sides. The outline's inverted hull culls its front faces. (A mirroring transform
/// changes which winding is the front: see `PipelineKey::mirrored`.)
fn cull_mode(cullable: bool, outline: bool) -> Cull {
    match (outline, cullable) {
        (true, _) => Cull::Front,
        (false, true) => Cull::Back,
        (false, false) => Cull::None,
    }
}

/// The attachments of a `width` × `height` frame under `options`: colour (cleared to the
/// background), and with per-term images seven float attachments (cleared to 0).
pub(crate) fn target_desc(
    width: u32,
    height: u32,
    options: RenderOptions,
    msaa: u32,
    background: DVec3,
) -> TargetDesc {
    let b = background.as_vec3();
    let background = [b.x, b.y, b.z, 1.0];
    let colors = attachment_formats(options.format, options.aovs)
        .into_iter()
        .enumerate()
        .map(|(i, format)| (format, if i == 0 { background } else { [0.0; 4] }))
        .collect();
    TargetDesc {
        width,
        height,
        colors,
        samples: msaa,
        depth_copy: false,
    }
}

/// One draw's buffers and uniforms, before its descriptor sets exist.
struct PrelightUpload {
    pipeline: Arc<Pipeline>,
    shaded: Option<Buffer>,
    faces: Option<Buffer>,
    count: u32,
    in_floats: u32,
    out_floats: u32,
}

/// A pushed outline's culling and packing passes, before their descriptor set exists.
struct CullUpload {
    tiles: Arc<Pipeline>,
    cull: Arc<Pipeline>,
    pack: Arc<Pipeline>,
    chosen: Buffer,
    counts: Buffer,
    kept: Buffer,
    command: Buffer,
    front_is_clockwise: bool,
}

struct Upload {
    vertices: Buffer,
    indices: Buffer,
    index_count: u32,
    /// The `Object` and `Material` blocks.
    uniforms: [Buffer; 2],
    pipeline: Arc<Pipeline>,
    /// A prelit draw's compute pass: its pipeline, output buffer, its input when that is not
    /// the vertex buffer (flat shading's faces), how many vertices or triangles, and the floats
    /// of one in and out.
    prelight: Option<PrelightUpload>,
    /// A pushed outline's culling and packing passes (`OutlineCull`, before its set exists).
    cull: Option<CullUpload>,
    block: ObjectBlock,
    model: DMat4,
    culled_bounds: Option<Bounds>,
}

impl Upload {
    fn new(
        renderer: &Renderer,
        vertex_data: &[f32],
        indices: &[u32],
        (block, model): (ObjectBlock, DMat4),
        material: &Material,
        pipeline: Arc<Pipeline>,
    ) -> Result<Upload, RenderError> {
        let device = renderer.device();
        Ok(Upload {
            vertices: Buffer::vertices(device, bytemuck::cast_slice(vertex_data))?,
            indices: Buffer::indices(device, indices)?,
            index_count: indices.len() as u32,
            uniforms: [
                Buffer::uniform(device, bytemuck::bytes_of(&block))?,
                Buffer::uniform(device, bytemuck::bytes_of(&MaterialBlock::new(material)))?,
            ],
            pipeline,
            prelight: None,
            cull: None,
            block,
            model,
            culled_bounds: None,
        })
    }
}

impl Renderer {
    /// Checks that a `width` × `height` frame with `msaa` samples per pixel fits the device
    /// before anything is allocated; `depth_copy`: the frame keeps a copy of its depth for the
    /// outline passes ([`budget::copies_depth`](super::budget::copies_depth)).
    pub fn check_size(
        &self,
        width: u32,
        height: u32,
        options: RenderOptions,
        msaa: u32,
        depth_copy: bool,
    ) -> Result<(), RenderError> {
        let max = self.device().limits().max_image_dimension_2d;
        if width > max || height > max {
            return Err(RenderError::ImageTooLarge { width, height, max });
        }
        let needed = TargetDesc {
            depth_copy,
            ..target_desc(width, height, options, msaa, DVec3::ZERO)
        }
        .bytes();
        let heap = self.device().largest_heap();
        if needed > heap {
            return Err(RenderError::OutOfMemory {
                width,
                height,
                needed_mib: needed >> 20,
                heap_mib: heap >> 20,
            });
        }
        Ok(())
    }

    /// The samples per pixel `msaa` asks for, if the device has them.
    fn check_samples(&self, msaa: u32) -> Result<(), RenderError> {
        if msaa == 1 || self.device().limits().supports_samples(msaa) {
            Ok(())
        } else {
            Err(RenderError::SamplesUnsupported(msaa))
        }
    }

    /// Builds everything `scene` needs on the GPU (meshes, uniforms, attachments, pipelines), so
    /// that [`draw`](Self::draw) can render it, once or many times (see
    /// [`PreparedFrame::set_camera`]).
    pub fn prepare(
        &mut self,
        scene: &Scene,
        options: RenderOptions,
    ) -> Result<PreparedFrame, RenderError> {
        self.prepare_region(scene, options, None)
    }

    /// Like [`prepare`](Self::prepare), for only `region` of the scene's image when it is given
    /// (a tile): the frame is the region's size, and its projection shows just that part of the
    /// full image's view.
    pub fn prepare_region(
        &mut self,
        scene: &Scene,
        options: RenderOptions,
        region: Option<Region>,
    ) -> Result<PreparedFrame, RenderError> {
        let (width, height) = region.map_or((scene.image.width, scene.image.height), |r| {
            (r.width, r.height)
        });
        scene.validate()?;
        // Every byte the frame needs, before anything is built or allocated.
        let estimate = super::budget::estimate(scene, options, width, height)?;
        super::budget::check_host(scene, &estimate)?;
        super::budget::check_device_meshes(scene, &estimate, self.device().largest_heap())?;
        self.check_size(
            width,
            height,
            options,
            scene.image.msaa,
            super::budget::copies_depth(scene, options),
        )?;
        self.check_samples(scene.image.msaa)?;
        let device = self.device().clone();

        // Uniforms of the frame: projection, ambient and the lights, in view space.
        let view = scene.camera.view();
        let projection = scene.camera.frame_projection(width, height, region);
        let lights = FrameLights::new(&scene.lights, &view, light_order(options));
        let frame_block = FrameBlock::new(
            &projection,
            scene.ambient,
            &lights.lights,
            scene.camera.is_orthographic(),
            [width, height],
        );
        let frame_buffer = Buffer::uniform(&device, bytemuck::bytes_of(&frame_block))?;

        let mut uploads = Vec::new();
        for (id, object) in scene.objects.iter().enumerate() {
            let key = PipelineKey::new(scene, object, &lights, options);
            // The model-view matrix is composed in f64: camera-relative, so far-away scenes keep
            // their precision in f32.
            let model = object.transform.matrix();
            let model_view = view * model;
            let block = ObjectBlock::new(
                &model_view,
                object.clamp_vertex_shades,
                object.two_sided,
                id,
            );
            let parts = object.parts();
            for part in &parts {
                let part_bounds = bounds(&part.mesh);
                let cullable = !object.two_sided
                    && part_bounds
                        .is_some_and(|b| beyond_near_plane(b, &model_view, scene.camera.near))
                    && part.mesh.is_closed();
                let key = key.with_cull(cull_mode(cullable, false));
                let pipeline = self.pipeline(key, &object.name)?;
                let layout = key.vertex_layout();
                // Flat shading lit in the vertex shader draws unshared triangles carrying their
                // face normal and centroid; lit before the draw, it draws a first vertex of
                // each triangle's own, which its compute pass shades; the others draw shared
                // vertices. All but the first in an order that shades each vertex about once.
                let mut faces = None;
                let (vertex_data, indices) = if key.lights_faces() {
                    let flat = part.mesh.in_draw_order().flat_faces();
                    let unlit = vec![[0.0f32; 3]; flat.positions.len()];
                    let columns: &[&[[f32; 3]]] = if key.has_back_shades() {
                        &[&flat.positions, &unlit, &unlit]
                    } else {
                        &[&flat.positions, &unlit]
                    };
                    faces = Some(flat.faces);
                    (
                        crate::mesh::layout::interleave(layout, columns),
                        flat.indices,
                    )
                } else if object.shading == ShadingMethod::Flat {
                    let flat = part.mesh.flat_shaded();
                    (flat.interleaved(), flat.mesh.indices)
                } else {
                    let mesh = part.mesh.in_draw_order();
                    let data = match object.shading {
                        ShadingMethod::VertexColors => vertex_colors(
                            &mesh,
                            layout,
                            &part.material,
                            object,
                            &model_view,
                            scene.ambient,
                            &lights.lights,
                        ),
                        // A prelit draw's compute pass reads positions and normals.
                        _ if key.prelit => mesh.interleaved(VertexLayout::PositionNormal),
                        _ => mesh.interleaved(layout),
                    };
                    (data, mesh.indices)
                };
                let mut upload = Upload::new(
                    self,
                    &vertex_data,
                    &indices,
                    (block, model),
                    &part.material,
                    pipeline,
                )?;
                upload.culled_bounds = part_bounds.filter(|_| cullable);
                if let Some(module) = key.prelight_module() {
                    let pipeline = self.prelight_pipeline(module?)?;
                    // Both passes read a position (or centroid) and a normal.
                    let in_floats = VertexLayout::PositionNormal.floats();
                    upload.prelight = Some(match faces {
                        // Flat: the pass reads the triangles and shades the part's vertices.
                        Some(faces) => PrelightUpload {
                            pipeline,
                            shaded: None,
                            count: (faces.len() / in_floats) as u32,
                            faces: Some(Buffer::storage(&device, bytemuck::cast_slice(&faces))?),
                            in_floats: in_floats as u32,
                            out_floats: layout.floats() as u32,
                        },
                        // Gouraud: the pass reads the part's vertices and writes the draw's.
                        None => {
                            let count = vertex_data.len() / in_floats;
                            PrelightUpload {
                                pipeline,
                                shaded: Some(Buffer::computed_vertices(
                                    &device,
                                    count * layout.stride() as usize,
                                )?),
                                faces: None,
                                count: count as u32,
                                in_floats: in_floats as u32,
                                out_floats: layout.floats() as u32,
                            }
                        }
                    });
                }
                uploads.push(upload);
            }
            // The outline pass, drawn after the object: the same triangles with normals averaged
            // over welded positions, so that hard edges (a cube's) leave no gaps in the hull.
            if let Some(outline) = &object.outline {
                let outline_key = key.outline(options).with_cull(cull_mode(true, true));
                let pipeline = self.pipeline(outline_key, &object.name)?;
                let block = block.with_outline(outline.width_px, outline.color);
                for part in &parts {
                    let smooth = part
                        .mesh
                        .with_smooth_normals(&NormalOptions::default())
                        .in_draw_order();
                    let input = VertexLayout::Outline;
                    let mut upload = Upload::new(
                        self,
                        &smooth.interleaved(input),
                        &smooth.indices,
                        (block, model),
                        &part.material,
                        pipeline.clone(),
                    )?;
                    if outline_key.pushed {
                        // Pushed once per vertex before the draw, its triangles chosen after the
                        // object is drawn (render/outline.rs).
                        let output = outline_key.vertex_layout();
                        let vertex_count = smooth.positions.len() as u32;
                        let pushed = Buffer::computed_vertices(
                            &device,
                            vertex_count as usize * output.stride() as usize,
                        )?;
                        let push = select(OUTLINE_PUSH_SHADER, outline_key.variant)
                            .ok_or(RenderError::MissingModule(OUTLINE_PUSH_SHADER))?;
                        let push = self.prelight_pipeline(push)?;
                        upload.prelight = Some(PrelightUpload {
                            pipeline: push,
                            shaded: Some(pushed),
                            faces: None,
                            count: vertex_count,
                            in_floats: input.floats() as u32,
                            out_floats: output.floats() as u32,
                        });
                        let runs = OutlineCull::runs(smooth.indices.len() as u32 / 3) as usize;
                        upload.cull = Some(CullUpload {
                            tiles: self.cull_pipeline(OUTLINE_TILES_SHADER)?,
                            cull: self.cull_pipeline(OUTLINE_CULL_SHADER)?,
                            pack: self.cull_pipeline(OUTLINE_PACK_SHADER)?,
                            chosen: Buffer::computed_indices(&device, 3 * RUN as usize * runs)?,
                            counts: Buffer::computed_indices(&device, runs)?,
                            kept: Buffer::computed_indices(&device, smooth.indices.len())?,
                            command: Buffer::indirect_draw(&device)?,
                            front_is_clockwise: outline_key.front_face() == FrontFace::Clockwise,
                        });
                    }
                    uploads.push(upload);
                }
            }
        }

        let culled = uploads.iter().filter(|u| u.cull.is_some()).count() as u32;
        let targets = OffscreenTargets::new(
            &device,
            &TargetDesc {
                // Culled outlines read the depth drawn before them from a copy.
                depth_copy: culled > 0,
                ..target_desc(
                    width,
                    height,
                    options,
                    scene.image.msaa,
                    scene.image.background,
                )
            },
        )?;
        let part_count = uploads.len() as u32;
        let prelit = uploads.iter().filter(|u| u.prelight.is_some()).count() as u32;
        let pool = DescriptorPool::new(
            &device,
            1 + part_count + prelit + culled,
            1 + 2 * part_count,
            crate::shader_constants::PRELIGHT_STORAGE_BUFFERS * prelit
                + CULL_STORAGE_BUFFERS * culled,
        )?;
        let frame_set = pool.allocate(&self.frame_layout, &[&frame_buffer])?;
        let mut parts = Vec::with_capacity(uploads.len());
        for upload in uploads {
            let set = pool.allocate(
                &self.object_layout,
                &[&upload.uniforms[0], &upload.uniforms[1]],
            )?;
            let cull = match (upload.cull, &upload.prelight, targets.depth_copy()) {
                (
                    Some(c),
                    Some(PrelightUpload {
                        shaded: Some(pushed),
                        ..
                    }),
                    Some((depth_copy, depth_tiles)),
                ) => Some(OutlineCull {
                    set: pool.allocate_storage(
                        &self.cull_set_layout,
                        &[
                            pushed,
                            &upload.indices,
                            &c.chosen,
                            &c.counts,
                            &c.kept,
                            &c.command,
                            depth_copy,
                            depth_tiles,
                        ],
                    )?,
                    tiles: c.tiles,
                    blocks: width.div_ceil(DEPTH_TILE) * height.div_ceil(DEPTH_TILE),
                    cull: c.cull,
                    pack: c.pack,
                    chosen: c.chosen,
                    counts: c.counts,
                    kept: c.kept,
                    command: c.command,
                    triangle_count: upload.index_count / 3,
                    front_is_clockwise: c.front_is_clockwise,
                    snap: outline::snap(device.limits().sub_pixel_precision_bits),
                }),
                _ => None,
            };
            let prelight = match upload.prelight {
                Some(p) => Some(Prelight {
                    set: pool.allocate_storage(
                        &self.storage_layout,
                        &[
                            p.faces.as_ref().unwrap_or(&upload.vertices),
                            p.shaded.as_ref().unwrap_or(&upload.vertices),
                        ],
                    )?,
                    shaded: p.shaded,
                    faces: p.faces,
                    pipeline: p.pipeline,
                    count: p.count,
                    in_floats: p.in_floats,
                    out_floats: p.out_floats,
                }),
                None => None,
            };
            parts.push(PartResources {
                vertices: upload.vertices,
                indices: upload.indices,
                index_count: upload.index_count,
                uniforms: upload.uniforms,
                set,
                pipeline: upload.pipeline,
                prelight,
                cull,
                block: upload.block,
                model: upload.model,
                culled_bounds: upload.culled_bounds,
            });
        }
        Ok(PreparedFrame {
            parts,
            frame_set,
            targets,
            frame_buffer,
            options,
            lights: scene.lights.clone(),
            ambient: scene.ambient,
            view_dependent_vertices: scene
                .objects
                .iter()
                .any(|o| o.shading == ShadingMethod::VertexColors),
            region,
            device,
        })
    }
}
