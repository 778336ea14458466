//! The page, embedded in the binary: plain HTML, CSS and JavaScript (no build step, nothing
//! fetched from elsewhere), and the shaders its editor starts from.

use serde_json::{Value, json};

pub const INDEX_HTML: &str = include_str!("page/index.html");
pub const APP_JS: &str = include_str!("page/app.js");
pub const STYLE_CSS: &str = include_str!("page/style.css");

/// The stages the editor can start from: the student template and vkshade's reference stages
/// of the two pipelines students' shaders replace.
const SHADERS: &[(&str, &str, &str, &str)] = &[
    (
        "student-template.frag",
        "frag",
        "phong",
        include_str!("../../docs/student-template.frag"),
    ),
    (
        "fragment_lit.frag",
        "frag",
        "phong",
        include_str!("../../shaders/fragment_lit.frag"),
    ),
    (
        "fragment_lit.vert",
        "vert",
        "phong",
        include_str!("../../shaders/fragment_lit.vert"),
    ),
    (
        "vertex_lit.vert",
        "vert",
        "gouraud",
        include_str!("../../shaders/vertex_lit.vert"),
    ),
    (
        "vertex_lit.frag",
        "frag",
        "gouraud",
        include_str!("../../shaders/vertex_lit.frag"),
    ),
];

/// The editor's starting points, for `GET /api/scene`, and the headers an `#include` finds.
pub fn shader_sources() -> Value {
    let starts: Vec<Value> = SHADERS
        .iter()
        .map(|(name, stage, pipeline, source)| {
            json!({ "name": name, "stage": stage, "pipeline": pipeline, "source": source })
        })
        .collect();
    let includes: Vec<&str> = crate::user_shader::BUILTIN_SOURCES
        .iter()
        .map(|(name, _)| *name)
        .collect();
    json!({ "starts": starts, "includes": includes })
}

/// The course pages the probe links to (`docs/`, embedded: the server reads no file on
/// request), by file name.
const COURSE_PAGES: &[(&str, &str)] = &[
    ("phong-model.md", include_str!("../../docs/phong-model.md")),
    ("lights.md", include_str!("../../docs/lights.md")),
    ("specular.md", include_str!("../../docs/specular.md")),
    ("parameters.md", include_str!("../../docs/parameters.md")),
    (
        "flat-vs-smooth.md",
        include_str!("../../docs/flat-vs-smooth.md"),
    ),
    (
        "vertex-normals.md",
        include_str!("../../docs/vertex-normals.md"),
    ),
    (
        "gouraud-vs-phong.md",
        include_str!("../../docs/gouraud-vs-phong.md"),
    ),
    ("toon.md", include_str!("../../docs/toon.md")),
];

/// The course page `name` (`specular.md`), as Markdown text.
pub fn course_page(name: &str) -> Option<&'static str> {
    COURSE_PAGES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}
