//! Scenes: what to render. Read from TOML ([`Scene::load`]) or built in code.
//!
//! A scene knows nothing of Vulkan. Every value in it has been validated: finite numbers,
//! positive sizes, known materials, at most [`MAX_LIGHTS`](crate::shading::MAX_LIGHTS) lights.

mod camera;
mod file;

use std::path::{Path, PathBuf};

use glam::DVec3;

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
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MeshSource {
    /// The UV sphere of [`mesh::uv_sphere`], centred at the origin.
    Sphere {
        segments: u32,
        rings: u32,
        radius: f64,
    },
}

impl MeshSource {
    pub fn build(&self) -> Mesh {
        match *self {
            MeshSource::Sphere {
                segments,
                rings,
                radius,
            } => mesh::uv_sphere(segments, rings, radius),
        }
    }
}

/// One thing in the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    pub name: String,
    pub mesh: MeshSource,
    pub material: Material,
    pub shading: ShadingMethod,
    /// Clamp each vertex shade to [0, 1] before interpolation (Gouraud only), as OpenGL's
    /// fixed-function pipeline did.
    pub clamp_vertex_shades: bool,
    /// Light back faces with the flipped normal (fragment-lit only so far).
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
