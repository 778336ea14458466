//! The requests: what each route reads, what it does and what it answers.

use std::time::Instant;

use base64::Engine as _;
use serde::Deserialize;
use serde_json::{Map, Value, json};

use std::sync::Arc;

use super::diagnostics::{diagnostics, every_diagnostic};
use super::document::{Resolved, SCENE_KEYS, StartScene};
use super::engine::{Engine, SOURCE_NAMES};
use super::images::{aov_for_display, encode_png};
use super::{ApiError, WorkerState as State, page, probe};
use crate::gpu::shaders::ShaderStage;
use crate::image::Rendered;
use crate::render::{Aov, RenderOptions, TargetFormat};
use crate::scene::Scene;
use crate::shading::{LightKind, ShadingMethod};
use crate::user_shader::{StageOverrides, UserShaderError};

/// An answer: status, body and what the log line adds.
pub struct Reply {
    pub status: u16,
    pub content_type: String,
    pub body: Vec<u8>,
    pub headers: Vec<(String, String)>,
    /// Appended to the request's log line.
    pub note: String,
    /// The renderer process gave up on its device: the server replaces it.
    pub abandon: bool,
    /// The renderer process holds too many compiled shaders (`Some(bytes)`): the server ends
    /// it after this answer, which frees them, and the next request starts another.
    pub retire: Option<u64>,
}

impl From<ApiError> for Reply {
    fn from(error: ApiError) -> Reply {
        Reply {
            status: error.status,
            content_type: "application/json".to_string(),
            body: error.json().into_bytes(),
            headers: Vec::new(),
            note: format!(": {}", error.message),
            abandon: false,
            retire: None,
        }
    }
}

impl Reply {
    pub fn ok(content_type: &str, body: impl Into<Vec<u8>>) -> Reply {
        Reply {
            status: 200,
            content_type: content_type.to_string(),
            body: body.into(),
            headers: Vec::new(),
            note: String::new(),
            abandon: false,
            retire: None,
        }
    }

    fn json(value: &Value) -> Reply {
        Reply::ok("application/json", value.to_string())
    }

    /// The reply as a message of the renderer process (its header and body).
    pub fn into_message(self) -> (Value, Vec<u8>) {
        let header = json!({
            "status": self.status,
            "content_type": self.content_type,
            "headers": self.headers,
            "note": self.note,
            "abandon": self.abandon,
            "retire": self.retire,
        });
        (header, self.body)
    }

    /// The reply a renderer process's message carries.
    pub fn from_message(header: &Value, body: Vec<u8>) -> Reply {
        let text = |key: &str| header[key].as_str().unwrap_or_default().to_string();
        Reply {
            status: header["status"]
                .as_u64()
                .and_then(|s| u16::try_from(s).ok())
                .unwrap_or(500),
            content_type: text("content_type"),
            body,
            headers: serde_json::from_value(header["headers"].clone()).unwrap_or_default(),
            note: text("note"),
            abandon: header["abandon"] == true,
            retire: header["retire"].as_u64(),
        }
    }

    /// Adds `note` to an error reply's message (and to its log line).
    pub fn add_to_error(&mut self, note: &str) {
        if let Ok(Value::Object(mut error)) = serde_json::from_slice::<Value>(&self.body)
            && let Some(Value::String(message)) = error.get("error")
        {
            let message = format!("{message}; {note}");
            self.note = format!(": {message}");
            error.insert("error".into(), Value::String(message));
            self.body = Value::Object(error).to_string().into_bytes();
        }
    }
}

/// Routes one request of the JSON interface (its origin already checked, its body read); `path`
/// may end in a query (`/api/scene?scene=gallery/toon_sphere.toml`).
pub fn handle(state: &State, method: &str, path: &str, body: &[u8]) -> Reply {
    let (path, query) = path.split_once('?').unwrap_or((path, ""));
    let result = match (method, path) {
        ("GET" | "HEAD", "/api/scene") => scene_answer(state, query),
        ("POST", "/api/render") => render(state, body),
        ("POST", "/api/probe") => probe_pixel(state, body),
        ("POST", "/api/compile") => compile(state, body),
        ("POST", "/api/grade") => grade(state, body),
        ("POST", "/api/save") => save(state, body),
        (_, "/api/scene") => Err(ApiError::method_not_allowed(format!(
            "{path} answers GET, not {method}"
        ))),
        (_, "/api/render" | "/api/probe" | "/api/compile" | "/api/grade" | "/api/save") => Err(
            ApiError::method_not_allowed(format!("{path} answers POST, not {method}")),
        ),
        _ => Err(ApiError::not_found(format!(
            "no such page: {}",
            crate::escape::text(&path.chars().take(100).collect::<String>())
        ))),
    };
    result.unwrap_or_else(Reply::from)
}

/// One of the page's files, with a policy that lets it use nothing but this server.
pub fn page_reply(text: &'static str, content_type: &str) -> Reply {
    let mut reply = Reply::ok(content_type, text);
    reply.headers.push((
        "Content-Security-Policy".to_string(),
        "default-src 'self'; img-src 'self' blob: data:; style-src 'self'; script-src 'self'; \
         connect-src 'self'; frame-ancestors 'none'"
            .to_string(),
    ));
    reply
}

fn lock(state: &State) -> std::sync::MutexGuard<'_, Engine> {
    // A panic while holding the engine leaves it usable (every operation is self-contained).
    state.engine.lock().unwrap_or_else(|e| e.into_inner())
}

/// The body as a JSON object.
fn json_object(body: &[u8]) -> Result<Map<String, Value>, ApiError> {
    if body.is_empty() {
        return Err(ApiError::bad_request(
            "the body is empty: send a JSON object",
        ));
    }
    match serde_json::from_slice::<Value>(body) {
        Ok(Value::Object(map)) => Ok(map),
        Ok(_) => Err(ApiError::bad_request("the body must be a JSON object")),
        Err(e) => Err(ApiError::bad_request(format!("malformed JSON: {e}"))),
    }
}

/// A request split in two: the scene's sections (overrides), and the request's own keys.
type Split = (Map<String, Value>, Map<String, Value>);

/// Splits a request into the scene's sections and the request's own `keys`; anything else is an
/// error naming what the request takes.
fn split_request(mut request: Map<String, Value>, keys: &[&str]) -> Result<Split, ApiError> {
    let mut own = Map::new();
    for key in keys {
        if let Some(value) = request.remove(*key) {
            own.insert(key.to_string(), value);
        }
    }
    if let Some(unknown) = request.keys().find(|k| !SCENE_KEYS.contains(&k.as_str())) {
        let takes = if keys.is_empty() {
            String::new()
        } else {
            format!(", and {}", keys.join(", "))
        };
        return Err(ApiError::bad_request(format!(
            "unknown key `{unknown}`: this request takes the scene's sections ({}){takes}",
            SCENE_KEYS.join(", ")
        )));
    }
    Ok((request, own))
}

/// A student's stages as a request gives them: `{"frag": "…", "vert": "…", "pipeline": "…"}`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ShaderRequest {
    frag: Option<String>,
    vert: Option<String>,
    pipeline: Option<String>,
}

fn shader_request(value: Option<Value>) -> Result<Option<ShaderRequest>, ApiError> {
    let Some(value) = value.filter(|v| !v.is_null()) else {
        return Ok(None);
    };
    let request: ShaderRequest =
        serde_json::from_value(value).map_err(|e| ApiError::bad_request(format!("shader: {e}")))?;
    if request.frag.is_none() && request.vert.is_none() {
        return Err(ApiError::bad_request(
            "shader: give the source of a \"frag\" or a \"vert\" stage (or no shader)",
        ));
    }
    Ok(Some(request))
}

/// The pipeline a student's stages replace stages of: named, or phong with a fragment stage,
/// gouraud with a vertex stage alone (as `--frag`/`--vert` and `--pipeline`).
fn pipeline_method(pipeline: Option<&str>, has_fragment: bool) -> Result<ShadingMethod, ApiError> {
    match pipeline {
        Some("phong") => Ok(ShadingMethod::Phong),
        Some("gouraud") => Ok(ShadingMethod::Gouraud),
        Some(other) => Err(ApiError::bad_request(format!(
            "pipeline: \"{other}\" is not a pipeline students' stages replace (phong or gouraud)"
        ))),
        None if has_fragment => Ok(ShadingMethod::Phong),
        None => Ok(ShadingMethod::Gouraud),
    }
}

/// Compiles the request's stages and checks them against their pipeline.
fn compile_stages(
    engine: &mut Engine,
    request: &ShaderRequest,
) -> Result<StageOverrides, UserShaderError> {
    let vertex = request
        .vert
        .as_deref()
        .map(|s| engine.compile(ShaderStage::Vertex, s))
        .transpose()?;
    let fragment = request
        .frag
        .as_deref()
        .map(|s| engine.compile(ShaderStage::Fragment, s))
        .transpose()?;
    let method = match pipeline_method(request.pipeline.as_deref(), fragment.is_some()) {
        Ok(method) => method,
        Err(e) => {
            return Err(UserShaderError::Interface {
                file: "pipeline".into(),
                message: e.message,
            });
        }
    };
    StageOverrides::new(method, vertex.as_ref(), fragment.as_ref())
}

/// The request's shader as stages, or a 400 with the first error in one line.
fn stages_or_error(
    engine: &mut Engine,
    request: Option<&ShaderRequest>,
) -> Result<Option<StageOverrides>, ApiError> {
    let Some(request) = request else {
        return Ok(None);
    };
    compile_stages(engine, request).map(Some).map_err(|e| {
        let first = diagnostics(&e)
            .first()
            .and_then(|d| {
                let place = match (d["file"].as_str(), d["line"].as_u64(), d["column"].as_u64()) {
                    (Some(f), Some(l), Some(c)) => format!("{f}:{l}:{c}: "),
                    (Some(f), Some(l), None) => format!("{f}:{l}: "),
                    (Some(f), None, _) => format!("{f}: "),
                    _ => String::new(),
                };
                d["message"].as_str().map(|m| format!("{place}{m}"))
            })
            .unwrap_or_else(|| e.to_string());
        ApiError::bad_request(format!("shader: {first}"))
    })
}

/// The scene a request's `"scene"` key names (one of the scene folders'), or the start scene.
fn base_scene(state: &State, name: Option<&Value>) -> Result<Arc<StartScene>, ApiError> {
    match name {
        None | Some(Value::Null) => Ok(state.start.clone()),
        Some(Value::String(name)) => state.scenes.get(name, false),
        Some(other) => Err(ApiError::bad_request(format!(
            "scene: expected the name of a scene of the scene folders, got {other}"
        ))),
    }
}

/// A scene request: its resolved scene, its own keys, and the scene it overrides.
type SceneRequest = (Resolved, Map<String, Value>, Arc<StartScene>);

/// A request's scene with its own keys: the resolved scene, the request's keys, and the scene
/// it overrides (the start scene, or the one its `"scene"` key names).
fn scene_request(state: &State, body: &[u8], keys: &[&str]) -> Result<SceneRequest, ApiError> {
    let mut keys = keys.to_vec();
    keys.push("scene");
    let (overrides, own) = split_request(json_object(body)?, &keys)?;
    let base = base_scene(state, own.get("scene"))?;
    Ok((base.resolve(&overrides)?, own, base))
}

/// A failure of the GPU while a student's shader ran is the shader's (an endless loop, say).
fn blame_shader(stages: Option<StageOverrides>) -> impl Fn(ApiError) -> ApiError {
    move |e| {
        if stages.is_some() && e.status == 504 {
            ApiError::unprocessable(format!(
                "the shader did not finish (an endless loop?): {}",
                e.message
            ))
        } else {
            e
        }
    }
}

/// The request's `shader`, compiled, with every object of `scene` given its shading method; `None`
/// without one.
fn shade_with_request(
    engine: &mut Engine,
    scene: &mut Scene,
    own: &serde_json::Map<String, Value>,
) -> Result<Option<StageOverrides>, ApiError> {
    let shader = shader_request(own.get("shader").cloned())?;
    let stages = stages_or_error(engine, shader.as_ref())?;
    if let Some(stages) = stages {
        scene.override_with(Some(stages.method), None, None);
    }
    Ok(stages)
}

/// `POST /api/render`: scene overrides (and `aov`, `shader`) → PNG.
fn render(state: &State, body: &[u8]) -> Result<Reply, ApiError> {
    let started = Instant::now();
    let (resolved, own, _) = scene_request(state, body, &["aov", "shader"])?;
    let aov = match own.get("aov") {
        None | Some(Value::Null) => None,
        Some(Value::String(name)) if name == "color" => None,
        Some(Value::String(name)) => Some(Aov::from_name(name).ok_or_else(|| {
            let names: Vec<&str> = Aov::ALL.iter().map(|a| a.name()).collect();
            ApiError::bad_request(format!(
                "aov: \"{name}\" is not a per-term image (color, {})",
                names.join(", ")
            ))
        })?),
        Some(other) => {
            return Err(ApiError::bad_request(format!(
                "aov: expected the name of a per-term image, got {other}"
            )));
        }
    };
    let tips = scene_tips(&resolved.document, &resolved.scene);
    let mut scene = resolved.scene;
    let mut engine = lock(state);
    let stages = shade_with_request(&mut engine, &mut scene, &own)?;
    let scene_ms = ms(started);
    let frame_started = Instant::now();
    let options = RenderOptions {
        aovs: aov.is_some(),
        user_stages: stages,
        ..RenderOptions::new(if aov.is_some() {
            TargetFormat::Float32
        } else {
            TargetFormat::Srgb8
        })
    };
    let frame = engine
        .render(&scene, options)
        .map_err(blame_shader(stages))?;
    drop(engine);
    let frame_ms = ms(frame_started);
    let encode_started = Instant::now();
    let image = match (aov, frame.color, frame.aovs) {
        (Some(aov), _, Some(aovs)) => aov_for_display(aov, &aovs.get(aov)),
        (None, Rendered::Srgb8(image), _) => image,
        _ => return Err(ApiError::internal("the frame has not the images asked for")),
    };
    let png = encode_png(&image)?;
    let png_ms = ms(encode_started);
    let total = ms(started);
    let mut reply = Reply::ok("image/png", png);
    reply.headers = vec![
        ("X-Frame-Time-Ms".to_string(), format!("{total:.2}")),
        (
            "Server-Timing".to_string(),
            format!("scene;dur={scene_ms:.2}, render;dur={frame_ms:.2}, png;dur={png_ms:.2}"),
        ),
        // The notes' tips the scene does not follow, for the page to show beside its sliders.
        ("X-Scene-Tips".to_string(), ascii_json(&tips)),
    ];
    reply.note = format!(" (scene {scene_ms:.1} ms, render {frame_ms:.1} ms, png {png_ms:.1} ms)");
    Ok(reply)
}

/// `POST /api/probe`: `{"x", "y"}` and overrides (and `shader`) → the terms at that pixel.
fn probe_pixel(state: &State, body: &[u8]) -> Result<Reply, ApiError> {
    let (resolved, own, _) = scene_request(state, body, &["x", "y", "shader"])?;
    let coordinate = |key: &str| -> Result<u32, ApiError> {
        match own.get(key) {
            None => Err(ApiError::bad_request(format!(
                "{key}: the probe needs the pixel's \"x\" and \"y\""
            ))),
            Some(v) => v
                .as_u64()
                .and_then(|v| u32::try_from(v).ok())
                .ok_or_else(|| {
                    ApiError::bad_request(format!(
                        "{key}: expected a pixel index (0, 1, …), got {v}"
                    ))
                }),
        }
    };
    let (x, y) = (coordinate("x")?, coordinate("y")?);
    let mut scene = resolved.scene;
    let mut engine = lock(state);
    let stages = shade_with_request(&mut engine, &mut scene, &own)?;
    let result = probe::probe(&mut engine, &scene, (x, y), stages).map_err(blame_shader(stages))?;
    Ok(Reply::json(&result))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CompileRequest {
    stage: String,
    source: String,
    pipeline: Option<String>,
}

/// `POST /api/compile`: `{"stage": "frag"|"vert", "source"}` → `{"ok": true}` or diagnostics.
fn compile(state: &State, body: &[u8]) -> Result<Reply, ApiError> {
    let request: CompileRequest = serde_json::from_value(Value::Object(json_object(body)?))
        .map_err(|e| ApiError::bad_request(e.to_string()))?;
    let shader = match request.stage.as_str() {
        "frag" => ShaderRequest {
            frag: Some(request.source),
            vert: None,
            pipeline: request.pipeline,
        },
        "vert" => ShaderRequest {
            frag: None,
            vert: Some(request.source),
            pipeline: request.pipeline,
        },
        other => {
            return Err(ApiError::bad_request(format!(
                "stage: \"{other}\" is not a stage (frag or vert)"
            )));
        }
    };
    if let Some(pipeline) = &shader.pipeline {
        pipeline_method(Some(pipeline), true)?;
    }
    let started = Instant::now();
    let mut engine = lock(state);
    let result = compile_stages(&mut engine, &shader);
    drop(engine);
    let compile_ms = ms(started);
    let mut reply = Reply::json(&match result {
        Ok(stages) => json!({
            "ok": true,
            "pipeline": stages.method.name(),
            "replaces": stages.replaced(),
            "file": if shader.frag.is_some() { SOURCE_NAMES.1 } else { SOURCE_NAMES.0 },
        }),
        Err(e) => {
            let (stage, source) = match (&shader.frag, &shader.vert) {
                (Some(source), _) => (ShaderStage::Fragment, source),
                (None, Some(source)) => (ShaderStage::Vertex, source),
                (None, None) => unreachable!("a compile request has one stage"),
            };
            json!({ "ok": false, "diagnostics": every_diagnostic(&e, stage, source) })
        }
    });
    reply.note = format!(" (compiled in {compile_ms:.1} ms)");
    Ok(reply)
}

/// `POST /api/grade`: `{"frag", "vert", "pipeline"}` → each grading scene's verdict, figures and
/// reference | yours | difference image.
fn grade(state: &State, body: &[u8]) -> Result<Reply, ApiError> {
    use crate::grade::{self as g, HEATMAP_SCALE, PASS_MAX_ABS, PASS_RMSE};
    let shader = shader_request(Some(Value::Object(json_object(body)?)))?
        .ok_or_else(|| ApiError::bad_request("give a \"frag\" or a \"vert\" stage to grade"))?;
    let mut engine = lock(state);
    let stages = match compile_stages(&mut engine, &shader) {
        Ok(stages) => stages,
        Err(e) => {
            return Ok(Reply::json(
                &json!({ "ok": false, "diagnostics": diagnostics(&e) }),
            ));
        }
    };
    let scenes = g::builtin_scenes();
    let results = engine
        .with_renderer(Some(stages), |renderer| {
            // A render error is the engine's to judge (a shader that never finishes); any other
            // is the grading scene's, reported below.
            let mut graded = Vec::new();
            for scene in &scenes {
                match g::grade(renderer, scene, stages) {
                    Err(g::GradeError::Render(e)) => return Err(e),
                    other => graded.push(other),
                }
            }
            Ok(graded)
        })
        .map_err(blame_shader(Some(stages)))?
        .into_iter()
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| ApiError::internal(e.to_string()))?;
    drop(engine);
    // The editor's text, for the line a hint points at (the lighting stage first).
    let mut sources: Vec<(&str, &str)> = [
        (SOURCE_NAMES.1, shader.frag.as_deref()),
        (SOURCE_NAMES.0, shader.vert.as_deref()),
    ]
    .into_iter()
    .filter_map(|(name, text)| Some((name, text?)))
    .collect();
    if stages.method == crate::shading::ShadingMethod::Gouraud {
        sources.reverse();
    }
    let mut results = results;
    for r in &mut results {
        if let Some(hint) = &mut r.hint {
            hint.locate(&sources);
        }
    }
    let mut passed = true;
    let mut out = Vec::new();
    for r in &results {
        passed &= r.passed;
        let image =
            crate::image::compare::triptych(&r.expected, &r.actual, &r.stats, HEATMAP_SCALE)
                .map_err(|e| ApiError::internal(e.to_string()))?;
        let png = encode_png(&image)?;
        let data_url = |png: Vec<u8>| {
            format!(
                "data:image/png;base64,{}",
                base64::engine::general_purpose::STANDARD.encode(png)
            )
        };
        // For a failure, the signed difference: blue where the reference is brighter, orange
        // where the shader is.
        let signed = if r.passed {
            None
        } else {
            let signed = g::signed_difference(&r.expected, &r.actual, HEATMAP_SCALE);
            Some(data_url(encode_png(&signed)?))
        };
        out.push(json!({
            "scene": r.name,
            "tests": r.description,
            "passed": r.passed,
            "rmse": r.stats.rmse,
            "max_abs": r.stats.max_abs,
            "worst": [r.stats.worst[0], r.stats.worst[1]],
            "expected_at_worst": r.expected_at_worst,
            "actual_at_worst": r.actual_at_worst,
            "hint": r.hint.as_ref().map(|h| h.to_string()),
            "concept": r.hint.as_ref().map(|h| h.concept.name()),
            "non_finite": r.non_finite.map(|n| json!({ "count": n.count, "first": n.first })),
            "image": data_url(png),
            "signed": signed,
        }));
    }
    let mut reply = Reply::json(&json!({
        "ok": true,
        "passed": passed,
        "pipeline": stages.method.name(),
        "replaces": stages.replaced(),
        "tolerance": { "max_abs": PASS_MAX_ABS, "rmse": PASS_RMSE },
        "heatmap_scale": HEATMAP_SCALE,
        "scenes": out,
    }));
    let failed = results.iter().filter(|r| !r.passed).count();
    reply.note = format!(" ({failed} of {} scenes failed)", results.len());
    Ok(reply)
}

/// `POST /api/save`: overrides → the scene file.
fn save(state: &State, body: &[u8]) -> Result<Reply, ApiError> {
    let (resolved, _, base) = scene_request(state, body, &[])?;
    let text = base.save_toml(&resolved.document)?;
    let mut reply = Reply::ok("application/toml; charset=utf-8", text);
    reply.headers.push((
        "Content-Disposition".to_string(),
        "attachment; filename=\"explore-scene.toml\"".to_string(),
    ));
    Ok(reply)
}

/// `GET /api/scene` (`?scene=NAME`: that scene of the scene folders, read from its file now).
fn scene_answer(state: &State, query: &str) -> Result<Reply, ApiError> {
    let mut name = None;
    for pair in query.split('&').filter(|p| !p.is_empty()) {
        let (key, value) = pair.split_once('=').unwrap_or((pair, ""));
        let decode = |s: &str| {
            percent_encoding::percent_decode_str(&s.replace('+', " "))
                .decode_utf8()
                .map(|s| s.into_owned())
                .map_err(|_| ApiError::bad_request("the query is not UTF-8"))
        };
        match decode(key)?.as_str() {
            "scene" => name = Some(decode(value)?),
            other => {
                return Err(ApiError::bad_request(format!(
                    "unknown query key `{}`: /api/scene takes `scene`",
                    crate::escape::text(&other.chars().take(100).collect::<String>())
                )));
            }
        }
    }
    let base = match &name {
        Some(name) => state.scenes.get(name, true)?,
        None => state.start.clone(),
    };
    Ok(Reply::json(&scene_json(state, &base, name.as_deref())))
}

/// A scene as the page starts from it.
fn scene_json(state: &State, start: &StartScene, name: Option<&str>) -> Value {
    let engine = lock(state);
    let device = engine.description().to_string();
    drop(engine);
    json!({
        "label": start.label,
        "name": name,
        "scene_folders": state.scenes.shown(),
        "docs": state.docs,
        "tips": scene_tips(start.document(), &start.scene),
        "scene": start.document(),
        "resolved": resolved_json(&start.scene),
        "obj_meshes": start.obj_meshes(),
        "aovs": Aov::ALL.iter().map(|a| a.name()).collect::<Vec<_>>(),
        // The object-id image's colours as bytes, for the page's legend.
        "object_palette": super::images::OBJECT_PALETTE
            .iter()
            .map(|c| c.map(|v| (255.0 * v).round() as u8))
            .collect::<Vec<_>>(),
        "shaders": page::shader_sources(),
        "limits": {
            "image": super::MAX_IMAGE_SIZE,
            "objects": super::MAX_OBJECTS,
            "triangles": super::MAX_TRIANGLES,
            "body_bytes": super::MAX_BODY,
        },
        "device": device,
    })
}

/// Every value of `scene` as it renders (defaults filled in), for the page's controls.
fn resolved_json(scene: &Scene) -> Value {
    let material = probe::material_json;
    let lights: Vec<Value> = scene
        .lights
        .iter()
        .map(|l| {
            json!({
                "kind": l.kind.name(),
                "position": l.position.to_array(),
                "direction": l.direction.to_array(),
                "intensity": l.intensity.to_array(),
                "attenuation": l.attenuation.to_array(),
                "cutoff_deg": l.cutoff_deg,
                "inner_deg": l.inner_deg,
                "exponent": l.exponent,
                "positional": l.kind != LightKind::Directional,
            })
        })
        .collect();
    let objects: Vec<Value> = scene
        .objects
        .iter()
        .map(|o| {
            json!({
                "name": o.name,
                "material": material(&o.material),
                "file_materials": o.file_materials && o.part_materials().len() > 1,
                "shading": o.shading.name(),
                "toon": {
                    "dark": o.material.toon.dark.to_array(),
                    "light": o.material.toon.light.to_array(),
                    "highlight": o.material.toon.highlight.to_array(),
                    "threshold": o.material.toon.threshold,
                    "highlight_threshold": o.material.toon.highlight_threshold,
                },
            })
        })
        .collect();
    json!({
        "image": {
            "width": scene.image.width,
            "height": scene.image.height,
            "msaa": scene.image.msaa,
            "background": scene.image.background.to_array(),
        },
        "camera": {
            "eye": scene.camera.eye.to_array(),
            "target": scene.camera.target.to_array(),
            "up": scene.camera.up.to_array(),
        },
        "ambient": scene.ambient.to_array(),
        "lights": lights,
        "objects": objects,
        "orthographic": scene.camera.is_orthographic(),
    })
}

/// The notes' parameter tips the scene's materials do not follow: per material (by its name in
/// the document, `null` for an object's default material), the objects that use it and the tips
/// in words, as `vkshade render` prints them.
fn scene_tips(document: &Map<String, Value>, scene: &Scene) -> Value {
    let mut out: Vec<Value> = Vec::new();
    for (index, object) in scene.objects.iter().enumerate() {
        let tips = object.material.tip_violations();
        if tips.is_empty() {
            continue;
        }
        let name = document
            .get("objects")
            .and_then(|o| o.get(index))
            .and_then(|o| o.get("material"))
            .and_then(Value::as_str);
        if let Some(name) = name
            && let Some(seen) = out.iter_mut().find(|t| t["material"] == name)
        {
            if let Some(objects) = seen["objects"].as_array_mut() {
                objects.push(json!(index));
            }
            continue;
        }
        out.push(json!({ "material": name, "objects": [index], "tips": tips }));
    }
    Value::Array(out)
}

/// JSON text with every character beyond ASCII escaped (`\u00b7`), for a header value.
fn ascii_json(value: &Value) -> String {
    let mut out = String::new();
    for c in value.to_string().chars() {
        if c.is_ascii() {
            out.push(c);
        } else {
            let mut units = [0u16; 2];
            for unit in c.encode_utf16(&mut units) {
                out.push_str(&format!("\\u{unit:04x}"));
            }
        }
    }
    out
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagnostics_from_compiler_messages() {
        let error = UserShaderError::Compile(
            "shader.frag:12:5: error: unknown variable `x`\n   12 |     x = 1.0;\n      |     ^\n\
             <vkshade>/shaders/lighting.glsl:40:1: error: something\nshader.frag: error: no place"
                .to_string(),
        );
        let d = diagnostics(&error);
        assert_eq!(d.len(), 3, "{d:?}");
        assert_eq!(d[0]["file"], "shader.frag");
        assert_eq!(d[0]["line"], 12);
        assert_eq!(d[0]["column"], 5);
        assert_eq!(d[0]["message"], "unknown variable `x`");
        assert_eq!(d[1]["file"], "<vkshade>/shaders/lighting.glsl");
        assert_eq!(d[1]["line"], 40);
        assert_eq!(d[2]["line"], Value::Null);
        assert_eq!(d[2]["message"], "no place");
    }

    #[test]
    fn unknown_request_keys_are_named() {
        let request = json_object(br#"{"image": {}, "colour": 1}"#).unwrap();
        let e = split_request(request, &["aov"]).err().unwrap();
        assert!(
            e.message.starts_with("unknown key `colour`"),
            "{}",
            e.message
        );
        assert_eq!(e.status, 400);
        let e = json_object(b"{\"image\": ").err().unwrap();
        assert!(e.message.starts_with("malformed JSON"), "{}", e.message);
        let e = json_object(b"[1, 2]").err().unwrap();
        assert_eq!(e.message, "the body must be a JSON object");
    }
}
