//! Scenes: what to render. Read from TOML ([`Scene::load`]) or built in code.
//!
//! A scene knows nothing of Vulkan. Every value in it has been validated: finite numbers,
//! positive sizes, known materials, at most [`MAX_LIGHTS`](crate::shading::MAX_LIGHTS) lights.

mod camera;
mod file;
mod validate;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{DMat4, DQuat, DVec3};

pub use camera::{Camera, Projection, Region};

use crate::mesh::{self, Mesh, NormalOptions, ObjMaterial, ObjModel, ObjPart};
use crate::shading::{Light, Material, ShadingMethod};

/// A scene that could not be read, with the place in the file where that is known.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}: {message}", file.display(), location.map(|(l, c)| format!(":{l}:{c}")).unwrap_or_default())]
pub struct SceneError {
    pub file: PathBuf,
    /// 1-based line and column.
    pub location: Option<(usize, usize)>,
    pub message: String,
}

/// Size and background of the image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageSettings {
    pub width: u32,
    pub height: u32,
    /// Linear RGB.
    pub background: DVec3,
    /// Samples per pixel: 1 (exact per-pixel values, the default for tests and studies) or 4
    /// (multisample anti-aliasing, resolved before readback).
    pub msaa: u32,
}

impl Default for ImageSettings {
    fn default() -> Self {
        ImageSettings {
            width: 512,
            height: 512,
            background: DVec3::ZERO,
            msaa: 1,
        }
    }
}

/// Where an object's triangles come from. Every primitive is centred at the origin, with
/// counter-clockwise triangles seen from outside and exact analytic normals (see `mesh`).
#[derive(Clone, Debug, PartialEq)]
pub enum MeshSource {
    /// The UV sphere of [`mesh::uv_sphere`].
    Sphere {
        segments: u32,
        rings: u32,
        radius: f64,
    },
    /// An axis-aligned cube with edge length `size` and hard edges ([`mesh::cube`]).
    Cube { size: f64 },
    /// A `size` × `size` square in the XZ plane facing +Y ([`mesh::plane`]).
    Plane { size: f64 },
    /// A torus around the Y axis ([`mesh::torus`]).
    Torus {
        major: f64,
        minor: f64,
        segments: u32,
        sides: u32,
    },
    /// A subdivided icosahedron projected onto a sphere ([`mesh::icosphere`]).
    Icosphere { subdivisions: u32, radius: f64 },
    /// An OBJ file (loaded with the scene), with the materials of its MTL files.
    Obj { path: PathBuf, model: Arc<ObjModel> },
    /// A mesh built in code (scenes made by programs and tests, not files).
    Inline(Arc<Mesh>),
}

/// Where an object's vertex normals come from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Normals {
    /// The mesh's own: analytic for primitives, the file's `vn` for an OBJ (computed by
    /// averaging where the file has none).
    File,
    /// Each triangle's face normal at its three corners (a faceted look, lit per pixel).
    Face,
    /// Computed from the faces: the notes' average, or area- or angle-weighted, optionally
    /// keeping edges sharper than a crease angle hard.
    Computed(NormalOptions),
}

/// One drawable piece of an object: its triangles and its material (an OBJ part's own, from
/// its MTL, or the object's).
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    pub mesh: Mesh,
    pub material: Material,
}

impl MeshSource {
    /// The triangles and normals as the source defines them (for an OBJ: one part per object,
    /// group or material run).
    fn raw_parts(&self) -> Vec<(Mesh, Option<&ObjPart>)> {
        let one = |mesh: Mesh| vec![(mesh, None)];
        match self {
            MeshSource::Sphere {
                segments,
                rings,
                radius,
            } => one(mesh::uv_sphere(*segments, *rings, *radius)),
            MeshSource::Cube { size } => one(mesh::cube(*size)),
            MeshSource::Plane { size } => one(mesh::plane(*size)),
            MeshSource::Torus {
                major,
                minor,
                segments,
                sides,
            } => one(mesh::torus(*major, *minor, *segments, *sides)),
            MeshSource::Icosphere {
                subdivisions,
                radius,
            } => one(mesh::icosphere(*subdivisions, *radius)),
            MeshSource::Obj { model, .. } => model
                .parts
                .iter()
                .map(|part| (part.to_mesh(&NormalOptions::default(), true), Some(part)))
                .collect(),
            MeshSource::Inline(mesh) => one(Mesh::clone(mesh)),
        }
    }

    /// The mesh with its own normals, all parts merged (for code that needs one mesh).
    pub fn build(&self) -> Mesh {
        let mut merged = Mesh::default();
        for (mesh, _) in self.raw_parts() {
            let base = merged.positions.len() as u32;
            merged.positions.extend(&mesh.positions);
            merged.normals.extend(&mesh.normals);
            merged.indices.extend(mesh.indices.iter().map(|i| i + base));
        }
        merged
    }
}

/// An MTL material as the notes' model reads it: Ka → k_a, Kd → k_d, Ks → k_s, Ns → n, Ke →
/// I_emit. `illum 0` is "colour only" (the surface shows Kd, unlit: I_emit = Kd, no reflection),
/// `illum 1` has no specular term, 2 and above are the full model. Without Ns, n = 32.
pub fn material_from_mtl(mtl: &ObjMaterial) -> Material {
    let rgb = |c: [f32; 3]| DVec3::from_array(c.map(f64::from));
    let mut material = Material {
        ka: rgb(mtl.ka),
        kd: rgb(mtl.kd),
        ks: rgb(mtl.ks),
        emission: mtl.emission.map_or(DVec3::ZERO, rgb),
        shininess: mtl.shininess.map_or(32.0, f64::from).max(0.0),
        ..Material::default()
    };
    match mtl.illum {
        Some(0) => {
            material = Material {
                emission: material.kd,
                ka: DVec3::ZERO,
                kd: DVec3::ZERO,
                ks: DVec3::ZERO,
                ..material
            }
        }
        Some(1) => material.ks = DVec3::ZERO,
        _ => {}
    }
    material
}

/// Where an object sits: scaled, then rotated about X, then Y, then Z (world axes, degrees,
/// right-handed), then translated. Its matrix is `T · Rz · Ry · Rx · S`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub translate: DVec3,
    pub rotate_deg: DVec3,
    pub scale: DVec3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform {
            translate: DVec3::ZERO,
            rotate_deg: DVec3::ZERO,
            scale: DVec3::ONE,
        }
    }
}

impl Transform {
    /// The model matrix (model space → world space), in f64.
    pub fn matrix(&self) -> DMat4 {
        let r = self.rotate_deg;
        let rotation = DQuat::from_rotation_z(r.z.to_radians())
            * DQuat::from_rotation_y(r.y.to_radians())
            * DQuat::from_rotation_x(r.x.to_radians());
        DMat4::from_scale_rotation_translation(self.scale, rotation, self.translate)
    }
}

/// One thing in the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    pub name: String,
    pub mesh: MeshSource,
    /// The object's material; parts of an OBJ with MTL materials use theirs instead, unless
    /// `file_materials` is off (a scene that names a material overrides the file's).
    pub material: Material,
    pub file_materials: bool,
    pub normals: Normals,
    pub shading: ShadingMethod,
    pub transform: Transform,
    /// Clamp each vertex shade to [0, 1] before interpolation (Gouraud only), as OpenGL's
    /// fixed-function pipeline did.
    pub clamp_vertex_shades: bool,
    /// Light back faces with the flipped normal (OpenGL's two-sided lighting).
    pub two_sided: bool,
    /// A silhouette outline (the inverted-hull pass), for toon shading or any other.
    pub outline: Option<Outline>,
}

/// The black line at the silhouette of the notes' non-photorealistic rendering.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outline {
    /// Width in pixels, constant on screen.
    pub width_px: f64,
    /// Linear RGB.
    pub color: DVec3,
}

impl Default for Outline {
    fn default() -> Self {
        Outline {
            width_px: 2.0,
            color: DVec3::ZERO,
        }
    }
}

impl Object {
    /// An object with the defaults of the scene format: grey plastic, Phong shading, the mesh's
    /// own normals, no transform, one-sided.
    pub fn new(name: impl Into<String>, mesh: MeshSource) -> Object {
        Object {
            name: name.into(),
            mesh,
            material: Material::default(),
            file_materials: true,
            normals: Normals::File,
            shading: ShadingMethod::Phong,
            transform: Transform::default(),
            clamp_vertex_shades: false,
            two_sided: false,
            outline: None,
        }
    }

    /// The materials its parts will be drawn with (without building the meshes).
    pub fn part_materials(&self) -> Vec<Material> {
        match &self.mesh {
            MeshSource::Obj { model, .. } if self.file_materials => model
                .parts
                .iter()
                .map(|p| p.material.as_ref().map_or(self.material, material_from_mtl))
                .collect(),
            _ => vec![self.material],
        }
    }

    /// What gets drawn: the mesh's parts with the normals the object asks for, each with its
    /// material.
    pub fn parts(&self) -> Vec<Part> {
        self.mesh
            .raw_parts()
            .into_iter()
            .map(|(mesh, obj_part)| {
                let mesh = match self.normals {
                    Normals::File => mesh,
                    Normals::Face => mesh.flat_shaded().mesh,
                    Normals::Computed(options) => mesh.with_smooth_normals(&options),
                };
                let material = match obj_part.and_then(|p| p.material.as_ref()) {
                    Some(mtl) if self.file_materials => material_from_mtl(mtl),
                    _ => self.material,
                };
                Part { mesh, material }
            })
            .collect()
    }
}

/// A scene: what to render. One read from a file is validated; one built in code is validated
/// by [`Scene::validate`] (which the renderer calls).
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The file it was read from, if any (mesh paths are relative to it).
    pub path: Option<PathBuf>,
    pub image: ImageSettings,
    pub camera: Camera,
    /// I_a, the ambient intensity.
    pub ambient: DVec3,
    pub lights: Vec<Light>,
    pub objects: Vec<Object>,
    /// Advice about the scene (the notes' parameter tips it does not follow), one line each.
    pub warnings: Vec<String>,
}

impl Default for Scene {
    /// The scene format's defaults: a 512 × 512 black image, the default camera, ambient 0.2,
    /// no lights and no objects. Add to it in code, then [`Scene::validate`] (the renderer
    /// validates every scene it prepares).
    fn default() -> Self {
        Scene {
            path: None,
            image: ImageSettings::default(),
            camera: Camera::default(),
            ambient: DVec3::splat(0.2),
            lights: Vec::new(),
            objects: Vec::new(),
            warnings: Vec::new(),
        }
    }
}

impl Scene {
    /// Reads and validates a scene file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let text = std::fs::read(path).map_err(|e| SceneError {
            file: path.to_path_buf(),
            location: None,
            message: format!("cannot read the scene: {e}"),
        })?;
        let text = String::from_utf8(text).map_err(|e| SceneError {
            file: path.to_path_buf(),
            location: None,
            message: format!(
                "the scene is not UTF-8 text (byte {})",
                e.utf8_error().valid_up_to()
            ),
        })?;
        let mut scene = Scene::from_toml(&text, path)?;
        scene.path = Some(path.to_path_buf());
        Ok(scene)
    }

    /// Parses and validates scene text; `file` only names it in errors.
    pub fn from_toml(text: &str, file: impl AsRef<Path>) -> Result<Scene, SceneError> {
        file::parse(text, file.as_ref())
    }

    /// The scene's file as the PNG `Scene` text chunk and messages name it, or "(scene)" for one
    /// built in code.
    pub fn label(&self) -> String {
        self.path
            .as_ref()
            .map_or("(scene)".to_string(), |p| p.display().to_string())
    }

    /// Applies the command line's overrides of the shading method and the image size.
    pub fn override_with(
        &mut self,
        shading: Option<ShadingMethod>,
        width: Option<u32>,
        height: Option<u32>,
    ) {
        if let Some(shading) = shading {
            for object in &mut self.objects {
                object.shading = shading;
            }
        }
        if let Some(width) = width {
            self.image.width = width;
        }
        if let Some(height) = height {
            self.image.height = height;
        }
    }
}
