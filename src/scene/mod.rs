//! Scenes: what to render. Read from TOML ([`Scene::load`]) or built in code.
//!
//! A scene knows nothing of Vulkan. Every value in it has been validated: finite numbers,
//! positive sizes, known materials, at most [`MAX_LIGHTS`](crate::shading::MAX_LIGHTS) lights.

mod camera;
mod file;
pub mod limits;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{DMat4, DQuat, DVec3};

pub use camera::{Camera, Projection, Region, beyond_near_plane};

use crate::mesh::{self, Mesh, NormalOptions, ObjMaterial, ObjModel, ObjPart};
use crate::shading::{Light, Material, ShadingMethod};

/// A scene that could not be read, with the place in the file where that is known. `Display` is
/// one line: control characters of the path and the message are escaped ([`crate::escape`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}: {}", crate::escape::path(file), location.map(|(l, c)| format!(":{l}:{c}")).unwrap_or_default(), crate::escape::text(message))]
pub struct SceneError {
    pub file: PathBuf,
    /// 1-based line and column.
    pub location: Option<(usize, usize)>,
    pub message: String,
}

/// Size and background of the image.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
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
    /// The vertices and triangles a mesh source makes (before normals or flat shading change them).
    /// Saturating: (2³² − 1 + 1)² and 2 × (2³² − 1)² pass `u64::MAX`, and wrapped they would look
    /// small.
    pub fn size(&self) -> (u64, u64) {
        let grid = |a: u32, b: u32| (u64::from(a) + 1).saturating_mul(u64::from(b) + 1);
        let quads = |a: u32, b: u32| {
            2u64.saturating_mul(u64::from(a))
                .saturating_mul(u64::from(b))
        };
        match self {
            MeshSource::Sphere {
                segments, rings, ..
            } => (
                grid(*segments, *rings),
                quads(*segments, rings.saturating_sub(1)),
            ),
            MeshSource::Cube { .. } => (24, 12),
            MeshSource::Plane { .. } => (4, 2),
            MeshSource::Torus {
                segments, sides, ..
            } => (grid(*segments, *sides), quads(*segments, *sides)),
            MeshSource::Icosphere { subdivisions, .. } => {
                let faces = 20u64 << (2 * subdivisions.min(&mesh::ICOSPHERE_MAX_SUBDIVISIONS));
                (faces / 2 + 2, faces)
            }
            MeshSource::Obj { model, .. } => (
                model.parts.iter().map(|p| p.positions.len() as u64).sum(),
                model.triangle_count() as u64,
            ),
            MeshSource::Inline(mesh) => (mesh.positions.len() as u64, mesh.triangle_count() as u64),
        }
    }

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
    let rgb = DVec3::from_array;
    let mut material = Material {
        ka: rgb(mtl.ka),
        kd: rgb(mtl.kd),
        ks: rgb(mtl.ks),
        emission: mtl.emission.map_or(DVec3::ZERO, rgb),
        shininess: mtl.shininess.unwrap_or(32.0),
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
#[non_exhaustive]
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
    /// material; the parts of one material merged into one (one draw each).
    ///
    /// An OBJ's parts are its `o`/`g` names and material runs, and an OBJ with one `o` per
    /// triangle has as many parts as triangles: drawn one by one, each with its own buffers and
    /// uniforms, 100 000 of them took 12 times the memory and 5 times the time of the same
    /// triangles in one part. Normals are computed per part before the merge, so merging
    /// changes no vertex; only the order of triangles of one material relative to another's
    /// changes, which shows only where two coincide exactly.
    pub fn parts(&self) -> Vec<Part> {
        let mut merged: Vec<Part> = Vec::new();
        let mut by_material: HashMap<MaterialKey, usize> = HashMap::new();
        for (mesh, obj_part) in self.mesh.raw_parts() {
            let mesh = match self.normals {
                Normals::File => mesh,
                Normals::Face => mesh.flat_shaded().mesh,
                Normals::Computed(options) => mesh.with_smooth_normals(&options),
            };
            let material = match obj_part.and_then(|p| p.material.as_ref()) {
                Some(mtl) if self.file_materials => material_from_mtl(mtl),
                _ => self.material,
            };
            let key = material_key(&material);
            let fits = |into: &Part| {
                (into.mesh.positions.len() as u64 + mesh.positions.len() as u64)
                    < u64::from(u32::MAX)
            };
            match by_material.get(&key) {
                Some(&i) if fits(&merged[i]) => {
                    let into = &mut merged[i].mesh;
                    let base = into.positions.len() as u32;
                    into.positions.extend_from_slice(&mesh.positions);
                    into.normals.extend_from_slice(&mesh.normals);
                    into.indices.extend(mesh.indices.iter().map(|i| i + base));
                }
                _ => {
                    by_material.insert(key, merged.len());
                    merged.push(Part { mesh, material });
                }
            }
        }
        merged
    }
}

/// A material's bits, to find equal materials with a hash.
type MaterialKey = [u64; 25];

fn material_key(m: &Material) -> MaterialKey {
    let mut key = [0u64; 25];
    let values = [
        m.ka,
        m.kd,
        m.ks,
        m.emission,
        m.toon.dark,
        m.toon.light,
        m.toon.highlight,
    ]
    .into_iter()
    .flat_map(|v| v.to_array())
    .chain([
        m.shininess,
        m.toon.threshold,
        m.toon.highlight_threshold,
        match m.specular {
            crate::shading::SpecularModel::Phong => 0.0,
            crate::shading::SpecularModel::Blinn => 1.0,
        },
    ]);
    for (k, v) in key.iter_mut().zip(values) {
        *k = v.to_bits();
    }
    key
}

/// A scene: what to render. One read from a file is validated; one built in code is validated
/// by [`Scene::validate`] (which the renderer calls).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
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
    /// The scene's own shader stages (its `[shaders]` table), if it names any.
    pub shaders: Option<ShaderFiles>,
}

/// A scene's own shader stages, its `[shaders]` table: GLSL files compiled when vkshade runs, in
/// place of vkshade's stages, as `vkshade render --frag/--vert` compile them (README, "Students'
/// shaders"). Every object is then shaded with the pipeline they replace stages of.
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct ShaderFiles {
    /// `vert = "…"`, resolved against the scene's folder.
    pub vertex: Option<PathBuf>,
    /// `frag = "…"`, resolved against the scene's folder.
    pub fragment: Option<PathBuf>,
    /// `pipeline = "phong" | "gouraud"`: which pipeline they replace stages of (default: Phong
    /// with a fragment stage, Gouraud with a vertex stage alone).
    pub pipeline: Option<ShadingMethod>,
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
            shaders: None,
        }
    }
}

impl Scene {
    /// Reads and validates a scene file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let text = crate::files::read(path, crate::files::SCENE).map_err(|e| SceneError {
            file: path.to_path_buf(),
            location: None,
            message: match e {
                crate::files::ReadError::Io(e) => format!("cannot read the scene: {e}"),
                other => format!("cannot read the scene: it {other}"),
            },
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

    /// Checks everything the renderer relies on, however the scene was made (a file, or code):
    /// every number representable in f32 and within its range, and what several numbers make
    /// together (the lighting equation's largest value, how far objects reach, the projection)
    /// within what f32 can hold. The limits and the reasons for them: [`limits`]. A scene read by
    /// [`Scene::load`] or [`Scene::from_toml`] has passed this already (its errors then name the
    /// line); call it again after changing a scene (`override_with` changes the aspect).
    pub fn validate(&self) -> Result<(), SceneError> {
        limits::check(self).map_err(|e| SceneError {
            file: self
                .path
                .clone()
                .unwrap_or_else(|| PathBuf::from("(scene)")),
            location: None,
            message: format!("{}: {}", e.key, e.message),
        })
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

#[cfg(test)]
mod tests {
    use super::*;

    fn obj_object(text: &str) -> Object {
        let model = match crate::mesh::parse_obj_bytes(text.as_bytes(), Path::new("t.obj"), None) {
            Ok(m) => m,
            Err(e) => panic!("{e}"),
        };
        Object::new(
            "t",
            MeshSource::Obj {
                path: PathBuf::from("t.obj"),
                model: Arc::new(model),
            },
        )
    }

    #[test]
    fn parts_of_one_material_are_drawn_as_one() {
        let mut text = String::new();
        for i in 0..1000 {
            text.push_str(&format!(
                "v {i} 0 0\nv {i} 1 0\nv {i} 0 1\no t{i}\nf -3 -2 -1\n"
            ));
        }
        let object = obj_object(&text);
        let MeshSource::Obj { model, .. } = &object.mesh else {
            unreachable!()
        };
        assert_eq!(model.parts.len(), 1000);
        let parts = object.parts();
        assert_eq!(parts.len(), 1);
        let mesh = &parts[0].mesh;
        assert_eq!(mesh.triangle_count(), 1000);
        assert_eq!(mesh.validate(), Ok(()));
        // The same vertices and normals, part after part.
        let separate: Vec<Mesh> = model
            .parts
            .iter()
            .map(|p| p.to_mesh(&NormalOptions::default(), true))
            .collect();
        let positions: Vec<[f32; 3]> = separate.iter().flat_map(|m| m.positions.clone()).collect();
        let normals: Vec<[f32; 3]> = separate.iter().flat_map(|m| m.normals.clone()).collect();
        assert_eq!(mesh.positions, positions);
        assert_eq!(mesh.normals, normals);
        assert_eq!(mesh.indices[3..6], [3, 4, 5]);
    }

    #[test]
    fn parts_of_different_materials_stay_apart() {
        let dir = match tempfile::tempdir() {
            Ok(d) => d,
            Err(e) => panic!("{e}"),
        };
        let mtl = "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n";
        assert!(std::fs::write(dir.path().join("m.mtl"), mtl).is_ok());
        let text = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n\
                    usemtl blue\nf 1 3 2\nusemtl red\nf 2 1 3\no other\nf 3 2 1\n";
        let model = match crate::mesh::parse_obj_bytes(
            text.as_bytes(),
            Path::new("t.obj"),
            Some(dir.path()),
        ) {
            Ok(m) => m,
            Err(e) => panic!("{e}"),
        };
        assert_eq!(model.parts.len(), 4);
        let object = Object::new(
            "t",
            MeshSource::Obj {
                path: PathBuf::from("t.obj"),
                model: Arc::new(model),
            },
        );
        let parts = object.parts();
        let kd: Vec<(f64, usize)> = parts
            .iter()
            .map(|p| (p.material.kd.x, p.mesh.triangle_count()))
            .collect();
        assert_eq!(kd, [(1.0, 3), (0.0, 1)]);
    }
}
