//! What a render will need, in bytes, before anything is built or allocated: each object's
//! vertices and triangles from its mesh source (a primitive's tessellation is arithmetic, an
//! OBJ was counted when it was read), the attachments from the image size, samples and per-term
//! images; checked against the device's largest heap and the host's available memory, so that a
//! scene that cannot fit is one line, not the out-of-memory killer.

use crate::gpu::TargetDesc;
use crate::host;
use crate::scene::{MeshSource, Object, Scene};
use crate::shading::ShadingMethod;

use super::options::RenderError;
use super::options::{FramePlan, target_desc};
use super::{RenderOptions, TargetFormat};

/// The vertices and triangles a mesh source makes ([`MeshSource::size`]).
pub fn mesh_size(source: &MeshSource) -> (u64, u64) {
    source.size()
}

/// Bytes of one vertex on the host while a mesh is built and prepared: position and normal
/// (24), the copy in draw order (24), the interleaved upload (up to 36), welding and normals'
/// scratch (24).
const HOST_BYTES_PER_VERTEX: u64 = 24 + 24 + 36 + 24;
/// … and of one triangle: its indices (12), in draw order (12), the sort key (16).
const HOST_BYTES_PER_TRIANGLE: u64 = 12 + 12 + 16;
/// A flat-shaded triangle has three vertices of its own: position, face normal, centroid.
const FLAT_BYTES_PER_TRIANGLE: u64 = 3 * 36 + 12;
/// What a draw costs on the device besides its data: buffers, uniforms and a descriptor set
/// (allocations are rounded up to pages).
const DEVICE_BYTES_PER_DRAW: u64 = 4 * 4096;
/// The most vertices one draw may index (32-bit indices).
const MAX_VERTICES: u64 = u32::MAX as u64;

/// What a render of a scene needs.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct Estimate {
    /// On the host: the meshes as they are built, and the frame read back and encoded.
    pub host: u64,
    /// The frame's part of `host`.
    pub host_frame: u64,
    /// The frame, in words, for messages: "a 16384x16384 image and its per-term images".
    pub frame: String,
    /// On the device: vertex and index buffers, uniforms, and the attachments.
    pub device_meshes: u64,
    pub device_targets: u64,
}

impl Estimate {
    pub fn device(&self) -> u64 {
        self.device_meshes + self.device_targets
    }
}

/// The largest object, in words, for messages: "object 2 (ball), a sphere of 1.25 G vertices".
fn describe(object: &Object, index: usize, vertices: u64) -> String {
    let kind = match &object.mesh {
        MeshSource::Sphere { .. } => "a sphere",
        MeshSource::Cube { .. } => "a cube",
        MeshSource::Plane { .. } => "a plane",
        MeshSource::Torus { .. } => "a torus",
        MeshSource::Icosphere { .. } => "an icosphere",
        MeshSource::Obj { .. } => "an OBJ mesh",
        MeshSource::Inline(_) => "a mesh",
    };
    format!(
        "objects[{index}] ({}), {kind} of {:.3} M vertices",
        object.name,
        vertices as f64 / 1e6
    )
}

/// The bytes `scene` needs under `options` for a `width` × `height` frame, or an error for an
/// object that no device could draw (more vertices than 32-bit indices reach).
pub fn estimate(
    scene: &Scene,
    options: RenderOptions,
    width: u32,
    height: u32,
) -> Result<Estimate, RenderError> {
    let mut estimate = Estimate::default();
    for (index, object) in scene.objects.iter().enumerate() {
        let (vertices, triangles) = mesh_size(&object.mesh);
        if vertices > MAX_VERTICES {
            return Err(RenderError::TooLarge {
                what: describe(object, index, vertices),
                needed: format!("{vertices} vertices"),
                limit: format!("at most {MAX_VERTICES} (32-bit indices)"),
            });
        }
        if triangles.saturating_mul(3) > MAX_VERTICES {
            return Err(RenderError::TooLarge {
                what: describe(object, index, vertices),
                needed: format!(
                    "{} indices ({triangles} triangles)",
                    triangles.saturating_mul(3)
                ),
                limit: format!("at most {MAX_VERTICES} per draw (32-bit indices)"),
            });
        }
        let flat = object.shading == ShadingMethod::Flat;
        let outline = u64::from(object.outline.is_some());
        let host = vertices * HOST_BYTES_PER_VERTEX + triangles * HOST_BYTES_PER_TRIANGLE;
        let flat_bytes = if flat {
            triangles * FLAT_BYTES_PER_TRIANGLE
        } else {
            0
        };
        estimate.host += host * (1 + outline) + flat_bytes;
        let data = vertices * 36 + triangles * 12;
        let parts = match &object.mesh {
            MeshSource::Obj { model, .. } => model.parts.len() as u64,
            _ => 1,
        };
        estimate.device_meshes +=
            (data + flat_bytes + parts * DEVICE_BYTES_PER_DRAW) * (1 + outline);
        // A culled outline (render/outline.rs): its pushed vertices (a vec4 each), the indices
        // of the triangles chosen and of those kept (at most all of them, twice) and the runs'
        // counts.
        if outline == 1 && culls_outlines(scene, options) {
            estimate.device_meshes +=
                vertices * 16 + triangles * 28 + parts * DEVICE_BYTES_PER_DRAW;
        }
    }
    let plan = frame_plan(scene, options)?;
    let desc = target_desc(
        width,
        height,
        options,
        scene.image.msaa,
        Default::default(),
        plan,
    );
    estimate.device_targets = target_bytes(&desc);
    // The frame read back, and as much again while it is encoded.
    let pixels = u64::from(width) * u64::from(height);
    let color = match options.format {
        TargetFormat::Srgb8 => 4,
        TargetFormat::Float32 => 16,
    };
    let aovs = if options.aovs { 7 * 16 } else { 0 };
    estimate.host_frame = pixels * (color + aovs) * 2;
    estimate.host += estimate.host_frame;
    estimate.frame = format!(
        "a {width}x{height} image{}",
        if options.aovs {
            " and its per-term images"
        } else {
            ""
        }
    );
    Ok(estimate)
}

/// `needed` bytes against `available`, as an error naming what asked for them.
fn fits(needed: u64, available: u64, what: &str, on: &str) -> Result<(), RenderError> {
    if needed <= available {
        return Ok(());
    }
    Err(RenderError::TooLarge {
        what: what.to_string(),
        needed: format!("about {} MiB of {on} memory", host::mib(needed)),
        limit: format!("{} MiB available", host::mib(available)),
    })
}

/// The largest object's description, for a message about the meshes.
fn meshes_what(scene: &Scene) -> String {
    scene
        .objects
        .iter()
        .enumerate()
        .map(|(i, o)| (i, o, mesh_size(&o.mesh).0))
        .max_by_key(|(_, _, v)| *v)
        .map_or("the scene".into(), |(i, o, v)| match scene.objects.len() {
            1 => describe(o, i, v),
            n => format!(
                "the scene's {n} objects (the largest: {})",
                describe(o, i, v)
            ),
        })
}

/// Checks the host's share of `estimate` against its available memory (where it can be read).
pub fn check_host(scene: &Scene, estimate: &Estimate) -> Result<(), RenderError> {
    if let Some(available) = host::available_memory() {
        let what = if 2 * estimate.host_frame >= estimate.host {
            estimate.frame.clone()
        } else {
            meshes_what(scene)
        };
        fits(estimate.host, available, &what, "host")?;
    }
    Ok(())
}

/// Checks the meshes' share of the device against its largest heap (the targets are checked
/// per frame or tile by `Renderer::check_size`).
pub fn check_device_meshes(
    scene: &Scene,
    estimate: &Estimate,
    heap: u64,
) -> Result<(), RenderError> {
    fits(estimate.device_meshes, heap, &meshes_what(scene), "device")
}

/// Whether `scene`'s outlines are pushed and culled in compute passes (render/outline.rs) rather
/// than in the vertex shader.
fn culls_outlines(scene: &Scene, options: RenderOptions) -> bool {
    super::outline::is_culled(scene.image.msaa, options)
}

/// Bytes of device memory a frame's targets take, with the copy of its depth (and its tiles)
/// where the targets' depth is copied.
pub(crate) fn target_bytes(desc: &TargetDesc) -> u64 {
    let copy = if desc.depth_copyable {
        super::outline::depth_copy_bytes(desc.width, desc.height)
    } else {
        0
    };
    desc.bytes() + copy
}

/// What a frame of `scene` needs under `options` besides its colours: a copy of its depth, the
/// per-pixel lighting's surfaces.
pub fn frame_plan(scene: &Scene, options: RenderOptions) -> Result<FramePlan, RenderError> {
    Ok(FramePlan {
        copies_depth: copies_depth(scene, options),
        per_pixel: super::per_pixel::lights_per_pixel(scene, options)?,
    })
}

/// Whether a frame of `scene` keeps a copy of its depth for the outline passes to read (culled
/// outlines read the depth drawn before them from a copy): 4 more bytes per pixel.
pub fn copies_depth(scene: &Scene, options: RenderOptions) -> bool {
    culls_outlines(scene, options) && scene.objects.iter().any(|o| o.outline.is_some())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh;

    #[test]
    fn primitive_sizes_are_what_the_builders_make() {
        let cases = [
            (
                MeshSource::Sphere {
                    segments: 17,
                    rings: 9,
                    radius: 1.0,
                },
                mesh::uv_sphere(17, 9, 1.0),
            ),
            (
                MeshSource::Torus {
                    major: 1.0,
                    minor: 0.3,
                    segments: 12,
                    sides: 7,
                },
                mesh::torus(1.0, 0.3, 12, 7),
            ),
            (
                MeshSource::Icosphere {
                    subdivisions: 3,
                    radius: 1.0,
                },
                mesh::icosphere(3, 1.0),
            ),
            (MeshSource::Cube { size: 1.0 }, mesh::cube(1.0)),
            (MeshSource::Plane { size: 1.0 }, mesh::plane(1.0)),
        ];
        for (source, built) in cases {
            assert_eq!(
                mesh_size(&source),
                (built.positions.len() as u64, built.triangle_count() as u64),
                "{source:?}"
            );
        }
    }

    #[test]
    fn a_sphere_too_large_for_32_bit_indices_is_refused_without_building_it() {
        let mut scene = Scene::default();
        scene.objects.push(Object::new(
            "huge",
            MeshSource::Sphere {
                segments: 200_000,
                rings: 100_000,
                radius: 1.0,
            },
        ));
        let e = estimate(&scene, RenderOptions::new(TargetFormat::Srgb8), 64, 64).unwrap_err();
        assert!(e.to_string().contains("objects[0] (huge), a sphere"), "{e}");
        assert!(e.to_string().contains("32-bit indices"), "{e}");
    }

    #[test]
    fn sizes_that_pass_u64_saturate_instead_of_wrapping() {
        // (2³²)² vertices wrapped to 0, and 2 × 4294901775 × 2147516408 triangles to a few
        // million: a sphere that no device can draw looked like a small one.
        let sphere = |segments, rings| MeshSource::Sphere {
            segments,
            rings,
            radius: 1.0,
        };
        assert_eq!(mesh_size(&sphere(u32::MAX, u32::MAX)).0, u64::MAX);
        assert_eq!(mesh_size(&sphere(4_294_901_775, 2_147_516_410)).1, u64::MAX);
        let torus = MeshSource::Torus {
            major: 1.0,
            minor: 0.3,
            segments: u32::MAX,
            sides: u32::MAX,
        };
        assert_eq!(mesh_size(&torus), (u64::MAX, u64::MAX));
        let mut scene = Scene::default();
        scene
            .objects
            .push(Object::new("wrapped", sphere(u32::MAX, u32::MAX)));
        let e = estimate(&scene, RenderOptions::new(TargetFormat::Srgb8), 64, 64).unwrap_err();
        assert!(e.to_string().contains("32-bit indices"), "{e}");
    }

    #[test]
    fn the_depth_copy_is_counted_where_outlines_are_culled() {
        let mut scene = Scene::default();
        scene
            .objects
            .push(Object::new("ball", MeshSource::Cube { size: 1.0 }));
        let options = RenderOptions::new(TargetFormat::Srgb8);
        let targets = |scene: &Scene, options| {
            estimate(scene, options, 64, 64)
                .map(|e| e.device_targets)
                .expect("a small scene fits")
        };
        let plain = targets(&scene, options);
        assert!(!copies_depth(&scene, options), "no outline, no copy");
        scene.objects[0].outline = Some(crate::scene::Outline::default());
        assert!(copies_depth(&scene, options));
        // 4 bytes per pixel for the copy, and the 8 x 8 blocks' farthest depths.
        assert!(
            targets(&scene, options) >= plain + 64 * 64 * 4,
            "the copy is counted"
        );
        let vertex_shader = options.with_outline_vertex_shader(true);
        assert!(!copies_depth(&scene, vertex_shader));
        assert_eq!(targets(&scene, vertex_shader), plain);
        scene.image.msaa = 4;
        assert!(
            !copies_depth(&scene, options),
            "multisampled outlines are not culled"
        );
    }
}
