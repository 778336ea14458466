//! Scenes: what to render. Read from TOML ([`Scene::load`]) or built in code.
//!
//! A scene knows nothing of Vulkan. Every value in it has been validated: finite numbers,
//! positive sizes, known materials, at most [`MAX_LIGHTS`](crate::shading::MAX_LIGHTS) lights.

mod camera;
mod file;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{DMat4, DQuat, DVec3};

pub use camera::Camera;

use crate::mesh::{self, Mesh};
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
}

impl Default for ImageSettings {
    fn default() -> Self {
        ImageSettings {
            width: 512,
            height: 512,
            background: DVec3::ZERO,
        }
    }
}

/// Where an object's triangles come from.
#[derive(Clone, Debug, PartialEq)]
pub enum MeshSource {
    /// The UV sphere of [`mesh::uv_sphere`], centred at the origin.
    Sphere {
        segments: u32,
        rings: u32,
        radius: f64,
    },
    /// A mesh built in code (scenes made by programs and tests, not files).
    Inline(Arc<Mesh>),
}

impl MeshSource {
    pub fn build(&self) -> Mesh {
        match self {
            MeshSource::Sphere {
                segments,
                rings,
                radius,
            } => mesh::uv_sphere(*segments, *rings, *radius),
            MeshSource::Inline(mesh) => Mesh::clone(mesh),
        }
    }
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
    pub material: Material,
    pub shading: ShadingMethod,
    pub transform: Transform,
    /// Clamp each vertex shade to [0, 1] before interpolation (Gouraud only), as OpenGL's
    /// fixed-function pipeline did.
    pub clamp_vertex_shades: bool,
    /// Light back faces with the flipped normal (OpenGL's two-sided lighting).
    pub two_sided: bool,
}

/// A validated scene.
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
