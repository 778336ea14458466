//! The pictures of `docs/`: which scene makes each one. `vkshade gallery -o DIR` renders them all
//! (`vkshade gallery -o docs/images` regenerates the committed ones), and `tests/gallery.rs`
//! renders them again and compares them with the committed files. This list is the only place
//! that pairs a picture with its scene.

use std::path::{Path, PathBuf};

use crate::scene::{Scene, SceneError};

/// Where the pictures live, relative to the repository root.
pub const IMAGES_DIR: &str = "docs/images";

/// One picture of the docs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Figure {
    /// Its file name in `docs/images/` (a PNG).
    pub image: &'static str,
    /// The scene it is rendered from, relative to the repository root.
    pub scene: &'static str,
    /// Width and height in place of the scene's own (for scenes shared with other uses).
    pub size: Option<(u32, u32)>,
}

const fn figure(image: &'static str, scene: &'static str) -> Figure {
    Figure {
        image,
        scene,
        size: None,
    }
}

const fn sized(image: &'static str, scene: &'static str, width: u32, height: u32) -> Figure {
    Figure {
        image,
        scene,
        size: Some((width, height)),
    }
}

/// Every picture in `docs/`, in the order of the pages that show them.
pub const FIGURES: &[Figure] = &[
    // README.md
    sized("sphere.png", "scenes/sphere.toml", 256, 256),
    figure(
        "sphere_s12_gouraud.png",
        "scenes/gallery/sphere_s12_gouraud.toml",
    ),
    figure(
        "sphere_s12_phong.png",
        "scenes/gallery/sphere_s12_phong.toml",
    ),
    // docs/phong-model.md
    figure("terms.png", "scenes/gallery/terms.toml"),
    sized("spot.png", "scenes/spot.toml", 256, 256),
    // docs/parameters.md
    sized("materials.png", "scenes/materials.toml", 512, 128),
    figure("presets.png", "scenes/gallery/presets.toml"),
    // docs/triangle-normals.md
    figure("icosphere_flat.png", "scenes/gallery/icosphere_flat.toml"),
    // docs/flat-vs-smooth.md
    figure("sphere_s12_flat.png", "scenes/gallery/sphere_s12_flat.toml"),
    figure("silhouette_s8.png", "scenes/gallery/silhouette_s8.toml"),
    // docs/vertex-normals.md
    figure("cube_average.png", "scenes/gallery/cube_average.toml"),
    figure("cube_area.png", "scenes/gallery/cube_area.toml"),
    figure("cube_angle.png", "scenes/gallery/cube_angle.toml"),
    figure("cube_crease30.png", "scenes/gallery/cube_crease30.toml"),
    figure("spot_average.png", "scenes/gallery/spot_average.toml"),
    figure("spot_area.png", "scenes/gallery/spot_area.toml"),
    figure("spot_angle.png", "scenes/gallery/spot_angle.toml"),
    figure("spot_crease30.png", "scenes/gallery/spot_crease30.toml"),
    // docs/gouraud-vs-phong.md
    figure(
        "sphere_s64_gouraud.png",
        "scenes/gallery/sphere_s64_gouraud.toml",
    ),
    figure(
        "sphere_s64_phong.png",
        "scenes/gallery/sphere_s64_phong.toml",
    ),
    // docs/comparison.md
    figure("torus_gouraud.png", "scenes/gallery/torus_gouraud.toml"),
    figure("torus_phong.png", "scenes/gallery/torus_phong.toml"),
    // docs/toon.md
    sized("toon.png", "scenes/toon.toml", 256, 128),
    figure("toon_sphere.png", "scenes/gallery/toon_sphere.toml"),
    figure(
        "toon_sphere_no_outline.png",
        "scenes/gallery/toon_sphere_no_outline.toml",
    ),
];

/// Loads every figure's scene from the checkout at `root` and pairs it with `out/<image>`.
/// The scenes' warnings (the notes' parameter tips) are kept in each scene.
pub fn jobs(root: &Path, out: &Path) -> Result<Vec<(Scene, PathBuf)>, SceneError> {
    FIGURES
        .iter()
        .map(|figure| {
            let mut scene = Scene::load(root.join(figure.scene))?;
            // The PNG's `Scene` text chunk names the scene as the list does, wherever `root` is.
            scene.path = Some(PathBuf::from(figure.scene));
            if let Some((width, height)) = figure.size {
                scene.override_with(None, Some(width), Some(height));
            }
            Ok((scene, out.join(figure.image)))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_pngs_and_the_scenes_exist() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut names = std::collections::BTreeSet::new();
        for figure in FIGURES {
            assert!(names.insert(figure.image), "{} twice", figure.image);
            assert!(figure.image.ends_with(".png"), "{}", figure.image);
            assert!(!figure.image.contains('/'), "{}", figure.image);
            assert!(root.join(figure.scene).is_file(), "{}", figure.scene);
        }
    }
}
