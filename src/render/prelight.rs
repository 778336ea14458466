//! Vertices lit before the draw, each once: on the CPU in f64 (the vertex-colors method, "vertex
//! colors become vertex shades") or, for Gouraud shading, in a compute pass on the GPU
//! (`shaders/vertex_lighting.comp`); and flat shading's triangles, each once, in a compute pass
//! (`shaders/face_lighting.comp`).

use std::sync::Arc;

use glam::{DMat4, DVec3};
use rayon::prelude::*;

use crate::gpu::{Access, Buffer, DescriptorSet, Dispatch, Pipeline};
use crate::mesh::{Mesh, VertexLayout, layout};
use crate::scene::Object;
use crate::shading::{Material, ViewLight, reference};

/// The compute passes' workgroup size (`local_size_x` of `vertex_lighting.comp` and
/// `face_lighting.comp`).
const GROUP: u32 = 64;

/// The vertex buffer of a vertex-colors object in `out` (front shades, or front and back):
/// position and the vertex shades computed by the f64 reference (`shading::reference`) in view
/// space.
pub(crate) fn vertex_colors(
    mesh: &Mesh,
    out: VertexLayout,
    material: &Material,
    object: &Object,
    model_view: &DMat4,
    ambient: DVec3,
    lights: &[ViewLight],
) -> Vec<f32> {
    let normal_matrix = model_view.inverse().transpose();
    let shade = |p: DVec3, n: DVec3| {
        let s = reference::phong_illumination(material, ambient, lights, p, n);
        let s = if object.clamp_vertex_shades {
            s.clamp(DVec3::ZERO, DVec3::ONE)
        } else {
            s
        };
        s.as_vec3().to_array()
    };
    let (front, back): (Vec<[f32; 3]>, Vec<[f32; 3]>) = mesh
        .positions
        .par_iter()
        .zip(&mesh.normals)
        .map(|(position, normal)| {
            let p = model_view.transform_point3(DVec3::from_array(position.map(f64::from)));
            let n = normal_matrix
                .transform_vector3(DVec3::from_array(normal.map(f64::from)))
                .normalize();
            let back = if object.two_sided {
                shade(p, -n)
            } else {
                [0.0; 3]
            };
            (shade(p, n), back)
        })
        .unzip();
    match out {
        VertexLayout::ShadedTwoSided => layout::interleave(out, &[&mesh.positions, &front, &back]),
        _ => layout::interleave(VertexLayout::Shaded, &[&mesh.positions, &front]),
    }
}

/// A prelit draw's compute pass: what it reads and writes, and what it runs.
pub(crate) struct Prelight {
    /// For Gouraud shading, what the pass writes: the draw's vertices, in the pipeline's shaded
    /// layout (it reads the part's vertex buffer). `None` for flat shading, whose pass writes the
    /// shades into the part's own vertex buffer.
    pub shaded: Option<Buffer>,
    /// For flat shading, what the pass reads: each triangle's centroid and face normal.
    pub faces: Option<Buffer>,
    /// What the pass reads (binding 0) and writes (binding 1), as storage buffers.
    pub set: DescriptorSet,
    pub pipeline: Arc<Pipeline>,
    /// The vertices (or triangles) it lights.
    pub count: u32,
    /// The floats of one vertex (or triangle) in, and of one vertex out.
    pub in_floats: u32,
    pub out_floats: u32,
}

impl Prelight {
    /// The pass's push constants: how many vertices (or triangles), and the floats of one in
    /// and out.
    pub fn push_constants(&self) -> Vec<u8> {
        let words = [self.count, self.in_floats, self.out_floats];
        bytemuck::cast_slice(&words).to_vec()
    }

    /// The buffer the draw takes its vertices from: what the pass wrote.
    pub fn output<'a>(&'a self, vertices: &'a Buffer) -> &'a Buffer {
        self.shaded.as_ref().unwrap_or(vertices)
    }

    /// The dispatch that lights every vertex (or triangle) of a part with `vertices`, with the
    /// frame's and the object's sets.
    pub fn dispatch<'a>(
        &'a self,
        vertices: &'a Buffer,
        sets: [&'a DescriptorSet; 2],
    ) -> Dispatch<'a> {
        let input = self.faces.as_ref().unwrap_or(vertices);
        Dispatch {
            pipeline: &self.pipeline,
            sets: vec![sets[0], sets[1], &self.set],
            push_constants: self.push_constants(),
            groups: self.count.div_ceil(GROUP),
            buffers: vec![
                (input, Access::Read),
                (self.output(vertices), Access::Write),
            ],
            reads_surfaces: false,
        }
    }
}
