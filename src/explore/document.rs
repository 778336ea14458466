//! Scenes as the page and the HTTP interface see them: the start scene's TOML as a JSON
//! document, requests that override it with the same keys (RFC 7386 merge patches), and the
//! way back to a validated [`Scene`] through vkshade's own TOML parser, so that a request is
//! checked exactly as a scene file is, and "Save scene" writes the TOML that was rendered.
//!
//! No file is read because of a request: an object's `mesh = { obj = "…" }` may only name an
//! OBJ of the start scene (loaded once, at start), and everything else is a primitive.

use std::path::{Path, PathBuf};

use serde_json::{Map, Value};

use super::ApiError;
use crate::scene::{MeshSource, Scene};

/// The TOML sections a request may override.
pub const SCENE_KEYS: [&str; 6] = [
    "image",
    "camera",
    "ambient",
    "lights",
    "materials",
    "objects",
];

/// The example scene, served when `vkshade explore` is given none.
pub const EXAMPLE_SCENE: &str = include_str!("../../scenes/sphere.toml");
/// What the example scene is called in messages and saved files.
pub const EXAMPLE_NAME: &str = "scenes/sphere.toml";

/// Explore renders images of at most this many pixels on a side.
pub const MAX_IMAGE_SIZE: u32 = 2048;
/// … with at most this many objects …
pub const MAX_OBJECTS: usize = 64;
/// … and this many triangles in all, so that no request stalls the server for long.
pub const MAX_TRIANGLES: u64 = 4_000_000;

/// An OBJ mesh of the start scene: the string its TOML gives, and the model loaded from it.
struct StartMesh {
    key: String,
    source: MeshSource,
    /// The file, absolute, for saved scenes (which may be saved anywhere).
    absolute: PathBuf,
}

/// The scene `vkshade explore` was started with.
pub struct StartScene {
    /// How the scene is named: its path as given, or [`EXAMPLE_NAME`].
    pub label: String,
    /// The TOML document as JSON (the keys of the file, nothing added).
    document: Map<String, Value>,
    meshes: Vec<StartMesh>,
    /// The scene, validated.
    pub scene: Scene,
}

/// A request's scene: the start document with the request's overrides, and the scene it is.
pub struct Resolved {
    pub document: Map<String, Value>,
    pub scene: Scene,
}

impl StartScene {
    /// Reads and validates a scene file (its OBJ meshes are loaded now, once).
    pub fn load(path: &Path) -> Result<StartScene, String> {
        let scene = Scene::load(path).map_err(|e| e.to_string())?;
        let text = crate::files::read_to_string(path, crate::files::SCENE)
            .map_err(|e| format!("{}: cannot read the scene: {e}", path.display()))?;
        let folder = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let folder = folder
            .canonicalize()
            .map_err(|e| format!("{}: {e}", folder.display()))?;
        StartScene::new(path.display().to_string(), &text, scene, Some(&folder))
    }

    /// The example sphere (`scenes/sphere.toml`, embedded in the binary).
    pub fn example() -> StartScene {
        let scene = Scene::from_toml(EXAMPLE_SCENE, EXAMPLE_NAME)
            .expect("the embedded example scene is valid");
        StartScene::new(EXAMPLE_NAME.to_string(), EXAMPLE_SCENE, scene, None)
            .expect("the embedded example scene is a document")
    }

    fn new(
        label: String,
        text: &str,
        scene: Scene,
        folder: Option<&Path>,
    ) -> Result<StartScene, String> {
        let table: toml::Table = toml::from_str(text).map_err(|e| format!("{label}: {e}"))?;
        let document = match serde_json::to_value(table) {
            Ok(Value::Object(map)) => map,
            _ => return Err(format!("{label}: the scene cannot be served as JSON")),
        };
        let mut meshes = Vec::new();
        let objects = document.get("objects").and_then(Value::as_array);
        for (index, object) in objects.into_iter().flatten().enumerate() {
            let Some(key) = obj_mesh(object) else {
                continue;
            };
            let (Some(object), Some(folder)) = (scene.objects.get(index), folder) else {
                continue;
            };
            if meshes.iter().any(|m: &StartMesh| m.key == key) {
                continue;
            }
            meshes.push(StartMesh {
                key: key.to_string(),
                source: object.mesh.clone(),
                absolute: folder.join(key),
            });
        }
        Ok(StartScene {
            label,
            document,
            meshes,
            scene,
        })
    }

    /// The start scene's document (the TOML file as JSON).
    pub fn document(&self) -> &Map<String, Value> {
        &self.document
    }

    /// The OBJ meshes a request may name (the strings of the start scene's TOML).
    pub fn obj_meshes(&self) -> Vec<&str> {
        self.meshes.iter().map(|m| m.key.as_str()).collect()
    }

    /// The start document with `overrides` merged in (RFC 7386: objects merge key by key, `null`
    /// removes a key, anything else, arrays included, replaces), validated as a scene file is,
    /// and within explore's limits.
    pub fn resolve(&self, overrides: &Map<String, Value>) -> Result<Resolved, ApiError> {
        let mut merged = Value::Object(self.document.clone());
        json_patch::merge(&mut merged, &Value::Object(overrides.clone()));
        let Value::Object(document) = merged else {
            unreachable!("merging an object into an object gives an object")
        };
        // OBJ meshes: only the start scene's, taken from memory. The parser sees a cube in their
        // place and the loaded model is put back afterwards.
        let mut for_parser = document.clone();
        let mut obj_objects = Vec::new();
        if let Some(objects) = for_parser.get_mut("objects").and_then(Value::as_array_mut) {
            for (index, object) in objects.iter_mut().enumerate() {
                let Some(key) = obj_mesh(object) else {
                    continue;
                };
                let Some(mesh) = self.meshes.iter().find(|m| m.key == key) else {
                    let known = match self.obj_meshes() {
                        k if k.is_empty() => "the start scene has none".to_string(),
                        k => format!("the start scene's: {}", k.join(", ")),
                    };
                    return Err(ApiError::bad_request(format!(
                        "objects[{index}].mesh.obj: explore reads no file on request: \
                         an OBJ mesh must be one of the start scene's ({known}) or a primitive"
                    )));
                };
                obj_objects.push((index, mesh.source.clone()));
                object["mesh"] = serde_json::json!({ "cube": {} });
            }
        }
        let text = to_toml(&for_parser)?;
        let mut scene = Scene::from_toml(&text, "request").map_err(|e| {
            let path = e
                .location
                .and_then(|(line, column)| key_path_at(&text, line, column));
            ApiError::bad_request(match path {
                Some(path) => format!("{path}: {}", e.message),
                None => e.message,
            })
        })?;
        for (index, source) in obj_objects {
            scene.objects[index].mesh = source;
        }
        check_limits(&scene)?;
        Ok(Resolved { document, scene })
    }

    /// `document` as a scene file that `vkshade render` renders exactly as explore did: the same
    /// keys and values, OBJ paths made absolute (the file may be saved anywhere).
    pub fn save_toml(&self, document: &Map<String, Value>) -> Result<String, ApiError> {
        let mut document = document.clone();
        if let Some(objects) = document.get_mut("objects").and_then(Value::as_array_mut) {
            for object in objects {
                let Some(key) = obj_mesh(object) else {
                    continue;
                };
                if let Some(mesh) = self.meshes.iter().find(|m| m.key == key) {
                    let path = mesh.absolute.to_str().ok_or_else(|| {
                        ApiError::bad_request(format!(
                            "{}: the path is not UTF-8 and cannot be written into TOML",
                            mesh.absolute.display()
                        ))
                    })?;
                    object["mesh"] = serde_json::json!({ "obj": path });
                }
            }
        }
        let body = to_toml(&document)?;
        Ok(format!(
            "# Saved by vkshade explore (from {}).\n\
             # `vkshade render THIS.toml -o out.png` renders the image the page showed.\n\n{body}",
            self.label
        ))
    }
}

/// The OBJ file an object's `mesh = { obj = "…" }` names, if that is its mesh.
fn obj_mesh(object: &Value) -> Option<&str> {
    object.get("mesh")?.get("obj")?.as_str()
}

/// A JSON document as TOML text (what vkshade's parser reads).
fn to_toml(document: &Map<String, Value>) -> Result<String, ApiError> {
    toml::to_string(document).map_err(|e| {
        ApiError::bad_request(format!(
            "the scene cannot be written as TOML: {}",
            e.to_string().trim().replace('\n', "; ")
        ))
    })
}

/// The key path (`materials.orange.shininess`, `lights[1].intensity`) of the innermost key or
/// value at 1-based `line` and `column` of `text`, a TOML document.
pub fn key_path_at(text: &str, line: usize, column: usize) -> Option<String> {
    let line_start: usize = text
        .split_inclusive('\n')
        .take(line.checked_sub(1)?)
        .map(str::len)
        .sum();
    let offset = line_start
        + text
            .get(line_start..)?
            .chars()
            .take(column.saturating_sub(1))
            .map(char::len_utf8)
            .sum::<usize>();
    let root = toml::de::DeTable::parse(text).ok()?;
    let mut found = None;
    find_in_table(root.get_ref(), "", offset, &mut found);
    found
}

/// Looks through every key and value of `table` (a table's own span is only its header, so
/// every entry is visited) for the innermost one whose span holds `offset`.
fn find_in_table(table: &toml::de::DeTable, path: &str, offset: usize, found: &mut Option<String>) {
    for (key, value) in table {
        let name = key.get_ref().as_ref();
        let here = if path.is_empty() {
            name.to_string()
        } else {
            format!("{path}.{name}")
        };
        if key.span().contains(&offset) {
            *found = Some(here.clone());
        }
        find_in_value(value, &here, offset, found);
    }
}

fn find_in_value(
    value: &toml::Spanned<toml::de::DeValue>,
    path: &str,
    offset: usize,
    found: &mut Option<String>,
) {
    match value.get_ref() {
        toml::de::DeValue::Table(table) => find_in_table(table, path, offset, found),
        toml::de::DeValue::Array(items) => {
            if value.span().contains(&offset) {
                *found = Some(path.to_string());
            }
            for (index, item) in items.iter().enumerate() {
                find_in_value(item, &format!("{path}[{index}]"), offset, found);
            }
        }
        _ if value.span().contains(&offset) => *found = Some(path.to_string()),
        _ => {}
    }
}

/// Explore's limits on what one request may ask the renderer for.
fn check_limits(scene: &Scene) -> Result<(), ApiError> {
    for (key, size) in [("width", scene.image.width), ("height", scene.image.height)] {
        if size > MAX_IMAGE_SIZE {
            return Err(ApiError::bad_request(format!(
                "image.{key}: {size} is too large: explore renders at most {MAX_IMAGE_SIZE} pixels"
            )));
        }
    }
    if scene.objects.len() > MAX_OBJECTS {
        return Err(ApiError::bad_request(format!(
            "objects: {} objects are too many: explore renders at most {MAX_OBJECTS}",
            scene.objects.len()
        )));
    }
    let mut total = 0u64;
    for (index, object) in scene.objects.iter().enumerate() {
        let triangles = triangle_count(&object.mesh);
        total = total.saturating_add(triangles);
        if total > MAX_TRIANGLES {
            return Err(ApiError::bad_request(format!(
                "objects[{index}].mesh: the scene would have {} triangles or more: explore renders \
                 at most {MAX_TRIANGLES}",
                total
            )));
        }
    }
    Ok(())
}

/// How many triangles a mesh source makes (before any is built), at most `u64::MAX`: 2 × a ×
/// b of two u32s can pass 2⁶⁴, and wrapped it would look small.
fn triangle_count(mesh: &MeshSource) -> u64 {
    let grid = |a: u32, b: u32| {
        2u64.saturating_mul(u64::from(a))
            .saturating_mul(u64::from(b))
    };
    match mesh {
        MeshSource::Sphere {
            segments, rings, ..
        } => grid(*segments, *rings),
        MeshSource::Torus {
            segments, sides, ..
        } => grid(*segments, *sides),
        MeshSource::Icosphere { subdivisions, .. } => {
            20u64.saturating_mul(4u64.saturating_pow(*subdivisions))
        }
        MeshSource::Cube { .. } => 12,
        MeshSource::Plane { .. } => 2,
        MeshSource::Obj { model, .. } => model.triangle_count() as u64,
        MeshSource::Inline(mesh) => mesh.triangle_count() as u64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn overrides(value: Value) -> Map<String, Value> {
        match value {
            Value::Object(map) => map,
            _ => panic!("an object"),
        }
    }

    fn error(value: Value) -> String {
        match StartScene::example().resolve(&overrides(value)) {
            Ok(_) => panic!("should fail"),
            Err(e) => e.message,
        }
    }

    #[test]
    fn the_example_document_is_the_file() {
        let start = StartScene::example();
        let d = start.document();
        assert_eq!(d["materials"]["orange"]["shininess"], json!(32.0));
        assert_eq!(d["lights"].as_array().map(Vec::len), Some(2));
        assert_eq!(d["objects"][0]["mesh"]["sphere"]["segments"], json!(64));
    }

    #[test]
    fn overrides_merge_and_arrays_replace() {
        let start = StartScene::example();
        let resolved = start
            .resolve(&overrides(json!({
                "materials": { "orange": { "shininess": 64 } },
                "lights": [{ "kind": "directional", "direction": [0, 0, -1] }],
                "image": { "width": 64, "height": 32 },
            })))
            .expect("valid");
        let scene = resolved.scene;
        assert_eq!(scene.objects[0].material.shininess, 64.0);
        // The rest of the material is the file's.
        assert_eq!(scene.objects[0].material.ks, glam::DVec3::splat(0.3));
        assert_eq!(scene.lights.len(), 1);
        assert_eq!((scene.image.width, scene.image.height), (64, 32));
        // null removes a key: the ambient intensity goes back to its default.
        let resolved = start
            .resolve(&overrides(json!({ "ambient": { "intensity": null } })))
            .expect("valid");
        assert_eq!(resolved.scene.ambient, glam::DVec3::splat(0.2));
        assert!(resolved.document["ambient"].get("intensity").is_none());
    }

    #[test]
    fn errors_name_the_key_path() {
        assert_eq!(
            error(json!({ "materials": { "orange": { "shininess": -1 } } })),
            "materials.orange.shininess: must not be negative (got -1)"
        );
        let e = error(json!({ "image": { "widht": 4 } }));
        assert!(e.starts_with("image.widht: unknown field `widht`"), "{e}");
        let e = error(json!({ "lights": [
            { "kind": "point", "position": [1, 1, 1] },
            { "kind": "point", "position": [1, 1, 1], "intensity": [1, -2, 1] },
        ] }));
        assert!(e.starts_with("lights[1].intensity"), "{e}");
        assert!(e.contains("must not be negative"), "{e}");
        let e = error(json!({ "objects": [{ "mesh": { "sphere": { "segments": 2 } } }] }));
        assert!(
            e.starts_with("objects[0].mesh.sphere.segments: must be at least 3"),
            "{e}"
        );
        let e = error(json!({ "image": { "msaa": 3 } }));
        assert!(e.starts_with("image.msaa: msaa must be 1 or 4"), "{e}");
    }

    #[test]
    fn explore_limits_are_errors() {
        let e = error(json!({ "image": { "width": 100000 } }));
        assert!(e.starts_with("image.width: 100000 is too large"), "{e}");
        let e = error(
            json!({ "objects": [{ "mesh": { "sphere": { "segments": 100000, "rings": 100000 } } }] }),
        );
        assert!(
            e.starts_with("objects[0].mesh: the scene would have"),
            "{e}"
        );
        // 2 × 4294901775 × 2147516409 is 2⁶⁴ + 1900334: wrapped in u64 it was 1.9 M triangles,
        // under the limit, and the request then failed with a 500.
        for (a, b, kind) in [
            (4_294_901_775u32, 2_147_516_409u32, "sphere"),
            (2_147_516_409, 4_294_901_775, "torus"),
            (u32::MAX, u32::MAX, "sphere"),
        ] {
            let (first, second) = if kind == "sphere" {
                ("segments", "rings")
            } else {
                ("segments", "sides")
            };
            let e = error(json!({ "objects": [{ "mesh": { kind: { first: a, second: b } } }] }));
            assert!(
                e.starts_with("objects[0].mesh: the scene would have 18446744073709551615"),
                "{kind} {a} × {b}: {e}"
            );
        }
    }

    #[test]
    fn no_obj_is_read_on_request() {
        let e = error(json!({ "objects": [{ "mesh": { "obj": "/etc/passwd" } }] }));
        assert!(e.contains("explore reads no file on request"), "{e}");
        assert!(!e.contains("root:"), "{e}");
    }

    #[test]
    fn obj_meshes_of_the_start_scene_come_from_memory() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/meshes.toml");
        let start = StartScene::load(&path).expect("spot scene");
        let keys = start.obj_meshes();
        assert_eq!(keys.len(), 1, "{keys:?}");
        let resolved = start
            .resolve(&overrides(json!({ "image": { "width": 32 } })))
            .expect("valid");
        let spot = &resolved.scene.objects[4];
        assert!(
            matches!(spot.mesh, MeshSource::Obj { .. }),
            "{:?}",
            spot.name
        );
        assert_eq!(spot.mesh, start.scene.objects[4].mesh);
        let saved = start.save_toml(&resolved.document).expect("saved");
        let absolute = path.parent().unwrap().canonicalize().unwrap().join(keys[0]);
        assert!(
            saved.contains(&format!("{:?}", absolute.display().to_string())),
            "{saved}"
        );
        let reloaded = Scene::from_toml(&saved, "saved.toml").expect("the saved scene parses");
        // The same triangles, normals and materials (the OBJ's path is now absolute).
        for (a, b) in reloaded.objects.iter().zip(&resolved.scene.objects) {
            assert_eq!(a.parts(), b.parts(), "{}", a.name);
        }
    }

    #[test]
    fn a_saved_scene_is_the_resolved_scene() {
        let start = StartScene::example();
        let resolved = start
            .resolve(&overrides(json!({
                "materials": { "orange": { "shininess": 71.123456789, "kd": [0.1, 0.2, 0.3] } },
            })))
            .expect("valid");
        let saved = start.save_toml(&resolved.document).expect("saved");
        let reloaded = Scene::from_toml(&saved, "saved.toml").expect("parses");
        assert_eq!(reloaded.objects, resolved.scene.objects);
        assert_eq!(reloaded.lights, resolved.scene.lights);
        assert_eq!(reloaded.camera, resolved.scene.camera);
        assert_eq!(reloaded.image, resolved.scene.image);
        assert_eq!(reloaded.ambient, resolved.scene.ambient);
    }

    #[test]
    fn key_paths_of_nested_places() {
        let text = "[image]\nwidth = 4\n\n[[lights]]\nkind = \"point\"\n\n[[lights]]\nkind = \"spot\"\nposition = [1, 2, 3]\n";
        assert_eq!(key_path_at(text, 2, 9).as_deref(), Some("image.width"));
        assert_eq!(
            key_path_at(text, 9, 13).as_deref(),
            Some("lights[1].position[0]")
        );
        assert_eq!(key_path_at(text, 8, 1).as_deref(), Some("lights[1].kind"));
    }
}
