//! Scenes the page may load by name while the server runs (`/?scene=gallery/toon_sphere.toml`),
//! so that the course's pages can link to their experiment: only `.toml` files inside the scene
//! folders the server was started with (`--scenes DIR`; by default the start scene's folder and
//! `scenes/` of the current directory), never an arbitrary path.
//!
//! A name is relative to one of the folders, in `/` steps, with no `..`, no absolute path and no
//! hidden step; the file it names must still lie inside that folder once its links are
//! resolved. The folders are searched in order and the first that has the file serves it.

use std::path::{Component, Path, PathBuf};
use std::sync::{Arc, Mutex};

use serde::{Deserialize, Serialize};

use super::ApiError;
use super::document::StartScene;

/// A scene name is at most this long.
const MAX_NAME: usize = 256;
/// At most this many loaded scenes are kept (the oldest is forgotten beyond).
const CACHE: usize = 16;

/// A folder whose scenes may be loaded: as given (for messages and labels) and canonical.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SceneFolder {
    pub shown: PathBuf,
    pub canonical: PathBuf,
}

impl SceneFolder {
    /// The folder `path`, if it is one.
    pub fn new(path: &Path) -> Result<SceneFolder, String> {
        let canonical = path
            .canonicalize()
            .map_err(|e| format!("{}: {e}", path.display()))?;
        if !canonical.is_dir() {
            return Err(format!("{}: not a folder", path.display()));
        }
        Ok(SceneFolder {
            shown: path.to_path_buf(),
            canonical,
        })
    }
}

/// The scene folders when none is named: the start scene's folder and `scenes/` of the current
/// directory (each once, where it exists).
pub fn default_folders(start: Option<&Path>) -> Vec<SceneFolder> {
    let mut candidates = Vec::new();
    if let Some(start) = start {
        let folder = start
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        candidates.push(folder.to_path_buf());
    }
    candidates.push(PathBuf::from("scenes"));
    let mut folders: Vec<SceneFolder> = Vec::new();
    for candidate in candidates {
        if let Ok(folder) = SceneFolder::new(&candidate)
            && !folders.iter().any(|f| f.canonical == folder.canonical)
        {
            folders.push(folder);
        }
    }
    folders
}

/// The loadable scenes: the folders, and the scenes loaded from them so far.
pub struct Scenes {
    folders: Vec<SceneFolder>,
    loaded: Mutex<Vec<(String, Arc<StartScene>)>>,
}

impl Scenes {
    pub fn new(folders: Vec<SceneFolder>) -> Scenes {
        Scenes {
            folders,
            loaded: Mutex::new(Vec::new()),
        }
    }

    /// The folders, as given, for the page.
    pub fn shown(&self) -> Vec<String> {
        self.folders
            .iter()
            .map(|f| f.shown.display().to_string())
            .collect()
    }

    /// The scene `name` names: read from its file when `fresh` (or when not loaded yet), else the
    /// one loaded before.
    pub fn get(&self, name: &str, fresh: bool) -> Result<Arc<StartScene>, ApiError> {
        let mut loaded = self.loaded.lock().unwrap_or_else(|e| e.into_inner());
        if !fresh && let Some((_, scene)) = loaded.iter().find(|(n, _)| n == name) {
            return Ok(scene.clone());
        }
        let (path, label) = self.find(name)?;
        let scene = Arc::new(StartScene::load_as(&path, label).map_err(ApiError::bad_request)?);
        loaded.retain(|(n, _)| n != name);
        if loaded.len() >= CACHE {
            loaded.remove(0);
        }
        loaded.push((name.to_string(), scene.clone()));
        Ok(scene)
    }

    /// The file `name` names in the first folder that has it, and its label (the folder as given
    /// joined with the name).
    fn find(&self, name: &str) -> Result<(PathBuf, String), ApiError> {
        let relative = check_name(name)?;
        if self.folders.is_empty() {
            return Err(ApiError::not_found(format!(
                "scene `{name}`: this server has no scene folders (start it with --scenes DIR)"
            )));
        }
        for folder in &self.folders {
            let Ok(file) = folder.canonical.join(&relative).canonicalize() else {
                continue;
            };
            // A link that leads out of the folder is not one of its scenes.
            if file.starts_with(&folder.canonical) && file.is_file() {
                let label = folder.shown.join(&relative).display().to_string();
                return Ok((file, label));
            }
        }
        Err(ApiError::not_found(format!(
            "scene `{name}`: no such scene in the scene folders ({})",
            self.shown().join(", ")
        )))
    }
}

/// `name` as a relative path of plain steps ending in `.toml`, or why it is not one.
fn check_name(name: &str) -> Result<PathBuf, ApiError> {
    let refuse = |why: &str| {
        Err(ApiError::bad_request(format!(
            "scene `{}`: {why}",
            crate::escape::text(&name.chars().take(100).collect::<String>())
        )))
    };
    if name.is_empty() || name.len() > MAX_NAME {
        return refuse("a scene is named by 1 to 256 characters");
    }
    if name.chars().any(|c| c.is_control() || c == '\\') {
        return refuse("the name has a control character or a backslash");
    }
    if !name.ends_with(".toml") {
        return refuse("only scene files (.toml) can be loaded");
    }
    let path = Path::new(name);
    let mut relative = PathBuf::new();
    for component in path.components() {
        match component {
            Component::Normal(step) if !step.to_string_lossy().starts_with('.') => {
                relative.push(step)
            }
            _ => {
                return refuse(
                    "a scene is named relative to a scene folder, without `..`, `.` steps, \
                     hidden files or an absolute path",
                );
            }
        }
    }
    Ok(relative)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenes() -> Scenes {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
        Scenes::new(vec![SceneFolder::new(&root).unwrap()])
    }

    #[test]
    fn a_scene_of_the_folder_loads() {
        let scene = scenes()
            .get("gallery/toon_sphere.toml", true)
            .expect("loads");
        assert!(
            scene.label.ends_with("scenes/gallery/toon_sphere.toml"),
            "{}",
            scene.label
        );
    }

    #[test]
    fn paths_out_of_the_folders_are_refused() {
        let scenes = scenes();
        for (name, status) in [
            ("../Cargo.toml", 400),
            ("/etc/passwd", 400),
            ("gallery/../../Cargo.toml", 400),
            ("./sphere.toml", 400),
            ("gallery/.hidden.toml", 400),
            ("sphere.obj", 400),
            ("", 400),
            ("a\\..\\b.toml", 400),
            ("nothing.toml", 404),
        ] {
            let e = scenes
                .get(name, true)
                .err()
                .unwrap_or_else(|| panic!("{name}"));
            assert_eq!(e.status, status, "{name}: {}", e.message);
        }
    }

    #[test]
    fn a_link_out_of_the_folder_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let outside = tempfile::tempdir().unwrap();
        let target = outside.path().join("secret.toml");
        std::fs::copy(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/sphere.toml"),
            &target,
        )
        .unwrap();
        std::os::unix::fs::symlink(&target, dir.path().join("link.toml")).unwrap();
        let scenes = Scenes::new(vec![SceneFolder::new(dir.path()).unwrap()]);
        let e = scenes.get("link.toml", true).err().expect("refused");
        assert_eq!(e.status, 404, "{}", e.message);
    }
}
