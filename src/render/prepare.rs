//! Scene → everything a frame needs on the GPU, in one pass over the objects: checked against
//! the device before anything is allocated, then the frame's targets and uniforms, then each
//! object's parts — vertex and index buffers in the layout of their pipeline, uniforms, the
//! descriptor sets, and the compute passes that light or push their vertices — each complete
//! when it is made.

use glam::DMat4;

use crate::gpu::{Buffer, Cull, DescriptorAllocator, DescriptorSet, FrontFace, OffscreenTargets};
use crate::mesh::{Mesh, NormalOptions, VertexLayout};
use crate::scene::{Object, Part, Region, Scene, beyond_near_plane};
use crate::shading::ShadingMethod;
use crate::shading::features::FrameLights;
use crate::shading::uniforms::{FrameBlock, MaterialBlock, ObjectBlock};

use super::budget;
use super::budget::target_desc;
use super::frame::{PartResources, PreparedFrame};
use super::options::FramePlan;
use super::outline::{self, DepthCopy, OutlineCull, RUN};
use super::per_pixel::{PartLighting, can_light_per_pixel};
use super::prelight::{Prelight, vertex_colors};
use super::variant::{
    OUTLINE_CULL_SHADER, OUTLINE_PACK_SHADER, OUTLINE_PUSH_SHADER, OUTLINE_TILES_SHADER,
    PipelineKey, light_order, select,
};
use super::{RenderError, RenderOptions, Renderer};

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

/// What every part of a frame is prepared with: the frame's set, its depth copy, where the
/// sets come from.
struct FrameContext<'a> {
    scene: &'a Scene,
    options: RenderOptions,
    lights: &'a FrameLights,
    view: DMat4,
    sets: DescriptorAllocator,
    depth_copy: Option<&'a DepthCopy>,
    /// Whether fragment-lit and toon parts are lit per pixel, and the last part's tag.
    per_pixel: bool,
    last_tag: u32,
}

/// One object's uniforms: its `Object` block and model matrix.
#[derive(Clone, Copy)]
struct ObjectUniforms {
    block: ObjectBlock,
    model: DMat4,
}

impl Renderer {
    /// Checks that a `width` × `height` frame with `msaa` samples per pixel fits the device
    /// before anything is allocated; `plan`: what else the frame needs
    /// ([`budget::frame_plan`]).
    pub fn check_size(
        &self,
        width: u32,
        height: u32,
        options: RenderOptions,
        msaa: u32,
        plan: FramePlan,
    ) -> Result<(), RenderError> {
        let max = self.device().limits().max_image_dimension_2d;
        if width > max || height > max {
            return Err(RenderError::ImageTooLarge { width, height, max });
        }
        let desc = target_desc(width, height, options, msaa, Default::default(), plan);
        let needed = budget::target_bytes(&desc);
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
        let estimate = budget::estimate(scene, options, width, height)?;
        budget::check_host(scene, &estimate)?;
        budget::check_device_meshes(scene, &estimate, self.device().largest_heap())?;
        let plan = budget::frame_plan(scene, options)?;
        let msaa = scene.image.msaa;
        self.check_size(width, height, options, msaa, plan)?;
        self.check_samples(msaa)?;
        let device = self.device().clone();

        let background = scene.image.background;
        let desc = target_desc(width, height, options, msaa, background, plan);
        let targets = OffscreenTargets::new(&device, &desc)?;
        // Culled outlines read the depth drawn before them from a copy.
        let depth_copy = match plan.copies_depth {
            true => Some(DepthCopy::new(&device, width, height)?),
            false => None,
        };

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
        let mut context = FrameContext {
            scene,
            options,
            lights: &lights,
            view,
            sets: DescriptorAllocator::new(&device),
            depth_copy: depth_copy.as_ref(),
            per_pixel: plan.per_pixel,
            last_tag: 0,
        };
        let frame_set = context.sets.buffers(&self.frame_layout, &[&frame_buffer])?;
        let surface_set = match plan.per_pixel {
            true => Some(context.sets.surfaces(&self.surfaces_set_layout, &targets)?),
            false => None,
        };

        let mut parts = Vec::new();
        for (id, object) in scene.objects.iter().enumerate() {
            self.prepare_object(&mut context, id, object, &mut parts)?;
        }
        Ok(PreparedFrame {
            parts,
            frame_set,
            targets,
            depth_copy,
            surface_set,
            frame_buffer,
            options,
            lights: scene.lights.clone(),
            ambient: scene.ambient,
            view_dependent_vertices: scene
                .objects
                .iter()
                .any(|o| o.shading == ShadingMethod::VertexColors),
            region,
            camera: scene.camera,
            view,
            projection,
            device,
        })
    }

    /// The draws of one object: one per part, then with an outline one per part of the hull.
    fn prepare_object(
        &mut self,
        context: &mut FrameContext,
        id: usize,
        object: &Object,
        parts: &mut Vec<PartResources>,
    ) -> Result<(), RenderError> {
        let key = PipelineKey::new(context.scene, object, context.lights, context.options);
        // The model-view matrix is composed in f64: camera-relative, so far-away scenes keep
        // their precision in f32.
        let model = object.transform.matrix();
        let model_view = context.view * model;
        let block = ObjectBlock::new(
            &model_view,
            object.clamp_vertex_shades,
            object.two_sided,
            id,
        );
        let uniforms = ObjectUniforms { block, model };
        let object_parts = object.parts();
        for part in &object_parts {
            parts.push(self.prepare_part(context, key, object, part, uniforms)?);
        }
        // The outline pass, drawn after the object: the same triangles with normals averaged
        // over welded positions, so that hard edges (a cube's) leave no gaps in the hull.
        if let Some(outline) = &object.outline {
            let uniforms = ObjectUniforms {
                block: block.with_outline(outline.width_px, outline.color),
                model,
            };
            for part in &object_parts {
                parts.push(self.prepare_hull(context, key, object, part, uniforms)?);
            }
        }
        Ok(())
    }

    /// A part's uniforms and their set.
    fn part_uniforms(
        &self,
        context: &mut FrameContext,
        uniforms: ObjectUniforms,
        part: &Part,
    ) -> Result<([Buffer; 2], DescriptorSet), RenderError> {
        let device = self.device();
        let material = MaterialBlock::new(&part.material);
        let buffers = [
            Buffer::uniform(device, bytemuck::bytes_of(&uniforms.block))?,
            Buffer::uniform(device, bytemuck::bytes_of(&material))?,
        ];
        let set = context
            .sets
            .buffers(&self.object_layout, &[&buffers[0], &buffers[1]])?;
        Ok((buffers, set))
    }

    /// One part of an object: its vertices in the layout of its pipeline, and for a prelit
    /// method the compute pass that lights them.
    fn prepare_part(
        &mut self,
        context: &mut FrameContext,
        key: PipelineKey,
        object: &Object,
        part: &Part,
        uniforms: ObjectUniforms,
    ) -> Result<PartResources, RenderError> {
        let device = self.device().clone();
        let model_view = context.view * uniforms.model;
        let part_bounds = part.mesh.bounds();
        let near = context.scene.camera.near;
        let cullable = !object.two_sided
            && part_bounds.is_some_and(|b| beyond_near_plane(b, &model_view, near))
            && part.mesh.is_closed();
        let key = key.with_cull(cull_mode(cullable, false));
        // Lit per pixel, the draw writes the surface and a pass after it lights the pixels.
        let lighting = match context.per_pixel && can_light_per_pixel(object, context.options) {
            true => {
                context.last_tag += 1;
                Some(PartLighting {
                    pipeline: self.pipeline(key.lighting(), &object.name)?,
                    tag: context.last_tag,
                })
            }
            false => None,
        };
        let pipeline = match lighting {
            Some(_) => self.pipeline(key.surface(), &object.name)?,
            None => self.pipeline(key, &object.name)?,
        };
        let layout = key.vertex_layout();
        let (vertex_data, indices, faces) =
            self.part_vertices(context, key, object, part, &model_view);
        let vertices = Buffer::vertices(&device, bytemuck::cast_slice(&vertex_data))?;
        let (buffers, set) = self.part_uniforms(context, uniforms, part)?;
        let prelight = match key.prelight_module() {
            None => None,
            Some(module) => {
                let pipeline = self.prelight_pipeline(module?)?;
                // Both passes read a position (or centroid) and a normal.
                let in_floats = VertexLayout::PositionNormal.floats();
                let (count, faces, shaded) = match faces {
                    // Flat: the pass reads the triangles and shades the part's vertices.
                    Some(faces) => (
                        faces.len() / in_floats,
                        Some(Buffer::storage(&device, bytemuck::cast_slice(&faces))?),
                        None,
                    ),
                    // Gouraud: the pass reads the part's vertices and writes the draw's.
                    None => {
                        let count = vertex_data.len() / in_floats;
                        let bytes = count * layout.stride() as usize;
                        (
                            count,
                            None,
                            Some(Buffer::computed_vertices(&device, bytes)?),
                        )
                    }
                };
                let input = faces.as_ref().unwrap_or(&vertices);
                let output = shaded.as_ref().unwrap_or(&vertices);
                let set = context
                    .sets
                    .buffers(&self.storage_layout, &[input, output])?;
                Some(Prelight {
                    shaded,
                    faces,
                    set,
                    pipeline,
                    count: count as u32,
                    in_floats: in_floats as u32,
                    out_floats: layout.floats() as u32,
                })
            }
        };
        Ok(PartResources {
            index_count: indices.len() as u32,
            indices: Buffer::indices(&device, &indices)?,
            vertices,
            uniforms: buffers,
            set,
            pipeline,
            prelight,
            cull: None,
            lighting,
            block: uniforms.block,
            model: uniforms.model,
            culled_bounds: part_bounds.filter(|_| cullable),
            bounds: part_bounds,
        })
    }

    /// A part's vertex data and indices in the layout of its pipeline, and for flat shading lit
    /// before the draw the triangles its compute pass reads.
    ///
    /// Flat shading lit in the vertex shader draws unshared triangles carrying their face normal
    /// and centroid; lit before the draw, it draws a first vertex of each triangle's own, which
    /// its compute pass shades; the others draw shared vertices. All but the first in an order
    /// that shades each vertex about once.
    fn part_vertices(
        &self,
        context: &FrameContext,
        key: PipelineKey,
        object: &Object,
        part: &Part,
        model_view: &DMat4,
    ) -> (Vec<f32>, Vec<u32>, Option<Vec<f32>>) {
        let layout = key.vertex_layout();
        if key.lights_faces() {
            let flat = part.mesh.in_draw_order().flat_faces();
            let unlit = vec![[0.0f32; 3]; flat.positions.len()];
            let columns: &[&[[f32; 3]]] = if key.has_back_shades() {
                &[&flat.positions, &unlit, &unlit]
            } else {
                &[&flat.positions, &unlit]
            };
            let data = crate::mesh::layout::interleave(layout, columns);
            return (data, flat.indices, Some(flat.faces));
        }
        if object.shading == ShadingMethod::Flat {
            let flat = part.mesh.flat_shaded();
            return (flat.interleaved(), flat.mesh.indices, None);
        }
        let mesh: Mesh = part.mesh.in_draw_order();
        let data = match object.shading {
            ShadingMethod::VertexColors => vertex_colors(
                &mesh,
                layout,
                &part.material,
                object,
                model_view,
                context.scene.ambient,
                &context.lights.lights,
            ),
            // A prelit draw's compute pass reads positions and normals.
            _ if key.prelit => mesh.interleaved(VertexLayout::PositionNormal),
            _ => mesh.interleaved(layout),
        };
        (data, mesh.indices, None)
    }

    /// One part of an object's outline: the inverted hull, and where it is culled the passes
    /// that push its vertices and choose its triangles (render/outline.rs).
    fn prepare_hull(
        &mut self,
        context: &mut FrameContext,
        key: PipelineKey,
        object: &Object,
        part: &Part,
        uniforms: ObjectUniforms,
    ) -> Result<PartResources, RenderError> {
        let device = self.device().clone();
        let outline_key = key
            .outline(context.options)
            .with_cull(cull_mode(true, true));
        let pipeline = self.pipeline(outline_key, &object.name)?;
        let smooth = part
            .mesh
            .with_smooth_normals(&NormalOptions::default())
            .in_draw_order();
        let input = VertexLayout::Outline;
        let vertices = Buffer::vertices(&device, bytemuck::cast_slice(&smooth.interleaved(input)))?;
        let indices = Buffer::indices(&device, &smooth.indices)?;
        let (buffers, set) = self.part_uniforms(context, uniforms, part)?;
        let mut hull = PartResources {
            index_count: smooth.indices.len() as u32,
            indices,
            vertices,
            uniforms: buffers,
            set,
            pipeline,
            prelight: None,
            cull: None,
            lighting: None,
            block: uniforms.block,
            model: uniforms.model,
            culled_bounds: None,
            bounds: None,
        };
        let Some(depth_copy) = context.depth_copy.filter(|_| outline_key.pushed) else {
            return Ok(hull);
        };
        // Pushed once per vertex before the draw, its triangles chosen after the object is drawn.
        let output = outline_key.vertex_layout();
        let vertex_count = smooth.positions.len() as u32;
        let bytes = vertex_count as usize * output.stride() as usize;
        let pushed = Buffer::computed_vertices(&device, bytes)?;
        let push = select(OUTLINE_PUSH_SHADER, outline_key.variant)
            .ok_or(RenderError::MissingModule(OUTLINE_PUSH_SHADER))?;
        let push_set = context
            .sets
            .buffers(&self.storage_layout, &[&hull.vertices, &pushed])?;
        let runs = OutlineCull::runs(hull.index_count / 3) as usize;
        let chosen = Buffer::computed_indices(&device, 3 * RUN as usize * runs)?;
        let counts = Buffer::computed_indices(&device, runs)?;
        let kept = Buffer::computed_indices(&device, hull.index_count as usize)?;
        let command = Buffer::indirect_draw(&device)?;
        let cull_set = context.sets.buffers(
            &self.cull_set_layout,
            &[
                &pushed,
                &hull.indices,
                &chosen,
                &counts,
                &kept,
                &command,
                &depth_copy.copy,
                &depth_copy.tiles,
            ],
        )?;
        hull.cull = Some(OutlineCull {
            set: cull_set,
            tiles: self.cull_pipeline(OUTLINE_TILES_SHADER)?,
            cull: self.cull_pipeline(OUTLINE_CULL_SHADER)?,
            pack: self.cull_pipeline(OUTLINE_PACK_SHADER)?,
            chosen,
            counts,
            kept,
            command,
            triangle_count: hull.index_count / 3,
            front_is_clockwise: outline_key.front_face() == FrontFace::Clockwise,
            snap: outline::snap(device.limits().sub_pixel_precision_bits),
        });
        hull.prelight = Some(Prelight {
            pipeline: self.prelight_pipeline(push)?,
            set: push_set,
            shaded: Some(pushed),
            faces: None,
            count: vertex_count,
            in_floats: input.floats() as u32,
            out_floats: output.floats() as u32,
        });
        Ok(hull)
    }
}
