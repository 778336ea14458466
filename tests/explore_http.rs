//! `vkshade explore`'s HTTP interface, as a script (or the page) uses it: renders, the pixel
//! probe against the GPU's pixel, compile errors on their lines, grading, saved scenes that
//! `vkshade render` reproduces, every bad request's status and one-line message, the Host and
//! Origin refusals, and a shader that never ends followed by a render that works.

mod common;
mod explore_server;

use common::{repo_path, vkshade};
use explore_server::{Server, decode_png};
use serde_json::{Value, json};

/// The largest channel difference of two 3-vectors in JSON.
fn max_abs(a: &Value, b: &Value) -> f64 {
    (0..3)
        .map(|i| (a[i].as_f64().unwrap() - b[i].as_f64().unwrap()).abs())
        .fold(0.0, f64::max)
}

fn add(a: &Value, b: &Value) -> Value {
    json!(
        (0..3)
            .map(|i| a[i].as_f64().unwrap() + b[i].as_f64().unwrap())
            .collect::<Vec<_>>()
    )
}

fn student(name: &str) -> String {
    std::fs::read_to_string(repo_path(&format!("tests/data/student/{name}"))).unwrap()
}

#[test]
fn the_page_and_its_files_are_served_and_fetch_nothing_from_elsewhere() {
    let server = Server::start(&[]);
    let page = server.get("/");
    assert_eq!(page.status, 200);
    assert_eq!(page.content_type, "text/html; charset=utf-8");
    let csp = page.header("Content-Security-Policy").unwrap_or_default();
    assert!(csp.contains("default-src 'self'"), "{csp}");
    assert!(page.text().contains(r#"<script src="/app.js""#));
    for (path, kind) in [("/app.js", "text/javascript"), ("/style.css", "text/css")] {
        let asset = server.get(path);
        assert_eq!(asset.status, 200, "{path}");
        assert!(asset.content_type.starts_with(kind), "{path}");
    }
    // Offline: no page file names a resource of another host.
    for path in ["/", "/app.js", "/style.css"] {
        let text = server.get(path).text();
        for scheme in ["http://", "https://", "//cdn", "@import"] {
            assert!(!text.contains(scheme), "{path} contains {scheme}");
        }
    }
    let scene = server.get("/api/scene");
    assert_eq!(scene.status, 200);
    let scene = scene.json();
    assert_eq!(scene["label"], "scenes/sphere.toml");
    assert_eq!(scene["scene"]["materials"]["orange"]["shininess"], 32.0);
    assert_eq!(scene["resolved"]["lights"].as_array().unwrap().len(), 2);
    assert_eq!(
        scene["resolved"]["objects"][0]["material"]["ks"],
        json!([0.3, 0.3, 0.3])
    );
    let starts = scene["shaders"]["starts"].as_array().unwrap();
    assert!(
        starts
            .iter()
            .any(|s| s["name"] == "student-template.frag" && s["stage"] == "frag")
    );
    server.assert_no_validation_messages();
}

#[test]
fn a_render_is_the_png_vkshade_render_writes_with_the_frame_time_in_a_header() {
    let server = Server::start(&[]);
    let answer = server.post("/api/render", "{}");
    assert_eq!(answer.status, 200, "{}", answer.text());
    assert_eq!(answer.content_type, "image/png");
    let frame_ms: f64 = answer
        .header("X-Frame-Time-Ms")
        .expect("the frame time")
        .parse()
        .expect("milliseconds");
    assert!(frame_ms > 0.0);
    assert!(
        answer
            .header("Server-Timing")
            .unwrap()
            .contains("render;dur=")
    );
    let served = decode_png(&answer.body);
    assert_eq!((served.width, served.height), (512, 512));

    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sphere.png");
    let status = vkshade()
        .args(["render", "scenes/sphere.toml", "-o"])
        .arg(&out)
        .arg("--quiet")
        .current_dir(repo_path(""))
        .status()
        .unwrap();
    assert!(status.success());
    let rendered = vkshade::image::read_png(&out).unwrap();
    assert!(
        served.pixels == rendered.pixels,
        "the served image is vkshade render's"
    );

    // An override changes the image, and only where the highlight is.
    let shinier = server.post(
        "/api/render",
        r#"{"materials": {"orange": {"shininess": 128}}}"#,
    );
    assert_eq!(shinier.status, 200, "{}", shinier.text());
    let shinier = decode_png(&shinier.body);
    let changed = served
        .pixels
        .iter()
        .zip(&shinier.pixels)
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        changed > 500 && changed < 512 * 512 / 2,
        "{changed} pixels changed"
    );
    assert!(
        server
            .log_when(|l| l.contains("POST /api/render 200"))
            .contains("POST /api/render 200")
    );
    server.assert_no_validation_messages();
}

#[test]
fn a_saved_scene_renders_exactly_what_explore_showed() {
    let server = Server::start(&["scenes/meshes.toml"]);
    // Every kind of control the page has: material, a light, the ambient light, a mesh, its
    // normals, the method, an outline, MSAA.
    let document = json!({
        "image": { "msaa": 4, "width": 320, "height": 200 },
        "ambient": { "intensity": [0.3, 0.25, 0.2] },
        "materials": { "gold": { "shininess": 17.25, "ks": [0.9, 0.7, 0.3] } },
        "lights": [
            { "kind": "spot", "position": [0.0, 4.0, 2.0], "direction": [0.0, -1.0, -0.5],
              "intensity": [2.0, 2.0, 2.0], "cutoff_deg": 40.0, "inner_deg": 25.0, "exponent": 2.0,
              "attenuation": [1.0, 0.1, 0.01] },
            { "kind": "directional", "direction": [1.0, -0.5, -1.0], "intensity": [0.3, 0.3, 0.3] }
        ],
    });
    let scene = server.get("/api/scene").json();
    let mut document = document.as_object().unwrap().clone();
    let mut objects = scene["scene"]["objects"].as_array().unwrap().clone();
    objects[1]["shading"] = json!("toon");
    objects[1]["outline"] = json!({ "width_px": 3.0 });
    objects[2]["mesh"] = json!({ "torus": { "segments": 20, "sides": 10 } });
    objects[2]["normals"] = json!("average");
    document.insert("objects".into(), Value::Array(objects));
    let body = Value::Object(document).to_string();
    let shown = server.post("/api/render", &body);
    assert_eq!(shown.status, 200, "{}", shown.text());
    let saved = server.post("/api/save", &body);
    assert_eq!(saved.status, 200, "{}", saved.text());
    assert!(saved.content_type.starts_with("application/toml"));
    assert!(
        saved
            .header("Content-Disposition")
            .unwrap()
            .contains("attachment")
    );
    let dir = tempfile::tempdir().unwrap();
    // Saved elsewhere than the start scene: its OBJ path must still resolve.
    let file = dir.path().join("saved.toml");
    std::fs::write(&file, &saved.body).unwrap();
    let rendered = explore_server::render_with_vkshade(&file);
    let shown = decode_png(&shown.body);
    assert_eq!((rendered.width, rendered.height), (320, 200));
    assert!(
        rendered.pixels == shown.pixels,
        "vkshade render of the saved scene is the image explore showed"
    );
    server.assert_no_validation_messages();
}

#[test]
fn the_probe_s_terms_sum_to_the_gpu_pixel_on_a_phong_sphere() {
    let server = Server::start(&[]);
    // The centre, the highlight (the point light is up and to the right), the rim, the dark side.
    let pixels = [
        (256, 256),
        (330, 180),
        (340, 170),
        (300, 220),
        (150, 380),
        (256, 60),
        (80, 256),
    ];
    let mut covered = 0;
    for (x, y) in pixels {
        let probe = server.post("/api/probe", &json!({ "x": x, "y": y }).to_string());
        assert_eq!(probe.status, 200, "{}", probe.text());
        let p = probe.json();
        if p["covered"] != true {
            continue;
        }
        covered += 1;
        let reference = &p["reference"];
        let gpu = &p["gpu"];
        // The equation's sum against the GPU's pixel.
        assert!(
            max_abs(&reference["sum"], &gpu["color"]) <= 1e-4,
            "({x}, {y}): {p}"
        );
        // Each term against the GPU's per-term image.
        for term in ["emission", "ambient", "diffuse", "specular"] {
            assert!(
                max_abs(&reference[term], &gpu[term]) <= 1e-4,
                "({x}, {y}) {term}: {p}"
            );
        }
        // The sum is the terms': emission + ambient + the lights' contributions.
        let mut sum = add(&reference["emission"], &reference["ambient"]);
        for light in p["lights"].as_array().unwrap() {
            sum = add(&sum, &light["contribution"]);
            let contribution = if light["lit"] == true {
                let f = light["f_rad"].as_f64().unwrap() * light["f_ang"].as_f64().unwrap();
                let d = add(&light["kd_il_n_dot_l"], &light["ks_il_cos_n"]);
                json!(
                    (0..3)
                        .map(|i| f * d[i].as_f64().unwrap())
                        .collect::<Vec<_>>()
                )
            } else {
                json!([0.0, 0.0, 0.0])
            };
            assert!(max_abs(&light["contribution"], &contribution) < 1e-12);
            assert!(light["L"].is_array() && light["R"].is_array(), "{light}");
            assert!(light["n_dot_l"].is_number() && light["r_dot_v"].is_number());
        }
        assert!(max_abs(&sum, &reference["sum"]) < 1e-12, "{p}");
        assert!(max_abs(&p["difference"]["color"], &json!([0, 0, 0])) <= 1e-4);
        assert_eq!(p["object"]["shading"], "phong");
        // N is unit length, V points to the eye.
        let n = &p["N"];
        let length: f64 = (0..3).map(|i| n[i].as_f64().unwrap().powi(2)).sum();
        assert!((length.sqrt() - 1.0).abs() < 1e-5);
    }
    assert!(covered >= 6, "{covered} of the probed pixels on the sphere");
    // The background: no surface, no equation.
    let corner = server.post("/api/probe", r#"{"x": 2, "y": 2}"#).json();
    assert_eq!(corner["covered"], false);
    assert_eq!(corner["gpu"]["color"], json!([0.0, 0.0, 0.0]));
    server.assert_no_validation_messages();
}

#[test]
fn the_probe_shows_what_gouraud_and_flat_shading_do_differently() {
    let server = Server::start(&[]);
    let coarse = |method: &str| {
        json!({
            "objects": [{ "mesh": { "sphere": { "segments": 8 } }, "material": "orange",
                          "shading": method }],
            "x": 300, "y": 220,
        })
        .to_string()
    };
    let phong = server.post("/api/probe", &coarse("phong")).json();
    let gouraud = server.post("/api/probe", &coarse("gouraud")).json();
    let flat = server.post("/api/probe", &coarse("flat")).json();
    let toon = server.post("/api/probe", &coarse("toon")).json();
    // The same surface point and the same reference in all four.
    for other in [&gouraud, &flat, &toon] {
        assert_eq!(other["P"], phong["P"]);
        assert!(max_abs(&other["reference"]["sum"], &phong["reference"]["sum"]) < 1e-12);
    }
    let off = |p: &Value| max_abs(&p["difference"]["color"], &json!([0, 0, 0]));
    assert!(off(&phong) <= 1e-4, "{phong}");
    // On 8 segments Gouraud's interpolated shades and flat's one shade per triangle are far off.
    assert!(off(&gouraud) > 1e-3, "{gouraud}");
    assert!(off(&flat) > 1e-3, "{flat}");
    assert!(
        gouraud["notes"][0]
            .as_str()
            .unwrap()
            .contains("interpolates")
    );
    assert!(
        gouraud["gpu"]["diffuse"].is_array(),
        "Gouraud has per-term images"
    );
    assert!(
        flat["gpu"].get("diffuse").is_none(),
        "flat shading has none"
    );
    assert!(
        ["dark", "light", "highlight"].contains(&toon["toon"]["tone"].as_str().unwrap()),
        "{toon}"
    );
    assert!(max_abs(&toon["toon"]["color"], &toon["gpu"]["color"]) < 1e-6);
    server.assert_no_validation_messages();
}

#[test]
fn compile_errors_come_with_their_lines_and_good_shaders_compile() {
    let server = Server::start(&[]);
    let compile = |stage: &str, source: &str| {
        let answer = server.post(
            "/api/compile",
            &json!({ "stage": stage, "source": source }).to_string(),
        );
        assert_eq!(answer.status, 200, "{}", answer.text());
        answer.json()
    };
    let ok = compile("frag", &student("correct.frag"));
    assert_eq!(ok["ok"], true, "{ok}");
    assert_eq!(ok["replaces"], json!(["fragment_lit.frag"]));

    // The typo of tests/data/student/syntax_error.frag, on line 10.
    let typo = compile("frag", &student("syntax_error.frag"));
    assert_eq!(typo["ok"], false);
    let d = &typo["diagnostics"][0];
    assert_eq!(d["file"], "shader.frag", "{typo}");
    assert_eq!(d["line"], 10, "{typo}");
    assert!(d["column"].as_u64().is_some(), "{typo}");
    assert!(d["message"].as_str().unwrap().contains("ambiant"), "{typo}");

    // A mistake on a line of our choosing.
    let mut lines: Vec<String> = student("correct.frag").lines().map(String::from).collect();
    let at = lines.iter().position(|l| l.contains("void main")).unwrap() + 2;
    lines.insert(at, "    float oops = ;".into());
    let broken = compile("frag", &lines.join("\n"));
    assert_eq!(broken["ok"], false);
    assert_eq!(broken["diagnostics"][0]["line"], at + 1, "{broken}");

    // Interface errors have no line.
    let interface = compile(
        "frag",
        "#include \"interface.glsl\"\nlayout(location = 0) out vec3 colour;\nvoid main() { colour = vec3(1.0); }\n",
    );
    assert_eq!(interface["ok"], false);
    assert_eq!(interface["diagnostics"][0]["line"], Value::Null);
    assert!(
        interface["diagnostics"][0]["message"]
            .as_str()
            .unwrap()
            .contains("out vec4 out_color"),
        "{interface}"
    );

    // Includes find vkshade's embedded shaders only: nothing is read from disk.
    let include = compile(
        "frag",
        "#include \"../../../../../../etc/passwd\"\nvoid main() {}\n",
    );
    assert_eq!(include["ok"], false);
    let message = include["diagnostics"][0]["message"].as_str().unwrap();
    assert!(
        message.contains("no such file among vkshade's shader sources"),
        "{include}"
    );
    assert!(!include.to_string().contains("root:"), "{include}");
    let lighting = compile(
        "frag",
        "#include \"interface.glsl\"\n#include \"lighting.glsl\"\nlayout(location = 0) in vec3 v_position;\n\
         layout(location = 1) in vec3 v_normal;\nlayout(location = 0) out vec4 out_color;\n\
         void main() { out_color = vec4(phong_illumination(v_position, normalize(v_normal)), 1.0); }\n",
    );
    assert_eq!(lighting["ok"], true, "{lighting}");

    // A vertex stage alone replaces Gouraud's, as `--vert` does.
    let vertex = std::fs::read_to_string(repo_path("shaders/vertex_lit.vert")).unwrap();
    let vert = compile("vert", &vertex);
    assert_eq!(vert["ok"], true, "{vert}");
    assert_eq!(vert["pipeline"], "gouraud");
    server.assert_no_validation_messages();
}

#[test]
fn a_compiled_shader_shades_the_view_and_grade_judges_it() {
    let server = Server::start(&[]);
    let plain = decode_png(&server.post("/api/render", "{}").body);
    // The reference stage as a student's: the same image (the uber shader against the
    // specialised variant: within the golden tolerance).
    let reference = std::fs::read_to_string(repo_path("shaders/fragment_lit.frag")).unwrap();
    let answer = server.post(
        "/api/render",
        &json!({ "shader": { "frag": reference } }).to_string(),
    );
    assert_eq!(answer.status, 200, "{}", answer.text());
    let mine = decode_png(&answer.body);
    common::judge_srgb8("explore-reference-frag", &plain, &mine).unwrap_or_else(|m| panic!("{m}"));
    // A shader of one colour colours every covered pixel.
    let red = "#include \"interface.glsl\"\nlayout(location = 0) out vec4 out_color;\n\
               void main() { out_color = vec4(1.0, 0.0, 0.0, 1.0); }\n";
    let answer = server.post(
        "/api/render",
        &json!({ "shader": { "frag": red } }).to_string(),
    );
    assert_eq!(answer.status, 200, "{}", answer.text());
    let red_image = decode_png(&answer.body);
    assert_eq!(red_image.at(256, 256), [255, 0, 0, 255]);
    assert_eq!(red_image.at(2, 2), [0, 0, 0, 255]);
    // A broken one is a bad request naming its line.
    let answer = server.post(
        "/api/render",
        &json!({ "shader": { "frag": student("syntax_error.frag") } }).to_string(),
    );
    assert_eq!(answer.status, 400);
    assert!(
        answer.error().starts_with("shader: shader.frag:10:"),
        "{}",
        answer.error()
    );

    let grade = |source: String| {
        let answer = server.post("/api/grade", &json!({ "frag": source }).to_string());
        assert_eq!(answer.status, 200, "{}", answer.text());
        answer.json()
    };
    let correct = grade(student("correct.frag"));
    assert_eq!(correct["ok"], true);
    assert_eq!(correct["passed"], true, "{correct}");
    let scenes = correct["scenes"].as_array().unwrap();
    assert_eq!(scenes.len(), vkshade::grade::BUILTIN_SCENES.len());
    for scene in scenes {
        assert_eq!(scene["passed"], true);
        assert!(
            scene["image"]
                .as_str()
                .unwrap()
                .starts_with("data:image/png;base64,")
        );
    }
    let wrong = grade(student("no_ambient.frag"));
    assert_eq!(wrong["passed"], false);
    let failed: Vec<&Value> = wrong["scenes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["passed"] == false)
        .collect();
    assert!(!failed.is_empty());
    // With the likely mistake named, and the signed difference.
    assert!(failed.iter().any(|s| s["hint"].is_string()), "{failed:?}");
    assert!(failed.iter().all(|s| {
        s["signed"]
            .as_str()
            .unwrap()
            .starts_with("data:image/png;base64,")
    }));
    // The difference image is reference | yours | difference.
    use base64::Engine as _;
    let data = failed[0]["image"].as_str().unwrap();
    let png = base64::engine::general_purpose::STANDARD
        .decode(data.trim_start_matches("data:image/png;base64,"))
        .unwrap();
    let image = decode_png(&png);
    assert!(
        image.width > 3 * image.height / 2,
        "three panels side by side"
    );
    // A NaN is counted and placed, not reported as no error; the hint names its line.
    let nan =
        grade(std::fs::read_to_string(repo_path("tests/mistakes/pow_without_max.frag")).unwrap());
    let directional = &nan["scenes"][0];
    assert_eq!(directional["passed"], false, "{directional}");
    assert!(directional["non_finite"]["count"].as_u64().unwrap() > 0);
    assert_eq!(directional["concept"], "not_finite");
    let hint = directional["hint"].as_str().unwrap();
    assert!(
        hint.contains("shader.frag:") && hint.contains("return pow(c, n);"),
        "{hint}"
    );
    let broken = grade(student("syntax_error.frag"));
    assert_eq!(broken["ok"], false);
    assert_eq!(broken["diagnostics"][0]["line"], 10);
    server.assert_no_validation_messages();
}

#[test]
fn the_per_term_images_render() {
    let server = Server::start(&[]);
    for aov in [
        "position",
        "normal",
        "emission",
        "ambient",
        "diffuse",
        "specular",
        "n_dot_l",
        "r_dot_v",
        "object_id",
    ] {
        let answer = server.post("/api/render", &json!({ "aov": aov }).to_string());
        assert_eq!(answer.status, 200, "{aov}: {}", answer.text());
        let image = decode_png(&answer.body);
        // Transparent where no surface is, opaque on the sphere.
        assert_eq!(image.at(2, 2)[3], 0, "{aov}");
        assert_eq!(image.at(256, 256)[3], 255, "{aov}");
    }
    // N·L of the point light: bright where it faces the light, blue (negative) on the far side.
    let n_dot_l = decode_png(&server.post("/api/render", r#"{"aov": "n_dot_l"}"#).body);
    let lit = n_dot_l.at(340, 170);
    let dark = n_dot_l.at(120, 400);
    assert!(lit[0] > 200 && lit[0] == lit[2], "{lit:?}");
    assert!(dark[0] == 0 && dark[2] > 0, "{dark:?}");
    server.assert_no_validation_messages();
}

#[test]
fn bad_requests_get_a_4xx_and_one_line_and_never_stop_the_server() {
    let server = Server::start(&[]);
    let cases: &[(&str, &str, &str, u16, &str)] = &[
        ("POST", "/api/render", "{\"image\": ", 400, "malformed JSON"),
        ("POST", "/api/render", "", 400, "the body is empty"),
        (
            "POST",
            "/api/render",
            "[1, 2]",
            400,
            "the body must be a JSON object",
        ),
        (
            "POST",
            "/api/render",
            r#"{"colour": 1}"#,
            400,
            "unknown key `colour`",
        ),
        (
            "POST",
            "/api/render",
            r#"{"image": {"widht": 4}}"#,
            400,
            "image.widht: unknown field `widht`",
        ),
        (
            "POST",
            "/api/render",
            r#"{"materials": {"orange": {"shininess": -1}}}"#,
            400,
            "materials.orange.shininess: must not be negative (got -1)",
        ),
        (
            "POST",
            "/api/render",
            r#"{"image": {"msaa": 3}}"#,
            400,
            "image.msaa: msaa must be 1 or 4",
        ),
        (
            "POST",
            "/api/render",
            r#"{"image": {"width": 0}}"#,
            400,
            "image.width: must be at least 1",
        ),
        (
            "POST",
            "/api/render",
            r#"{"image": {"width": 100000}}"#,
            400,
            "image.width: 100000 is too large",
        ),
        (
            "POST",
            "/api/render",
            r#"{"lights": [{"kind": "spot", "position": [0, 0, 3], "direction": [0, 0, -1], "cutoff_deg": 100}]}"#,
            400,
            "lights[0].cutoff_deg: cutoff_deg must be between 0 and 90 degrees",
        ),
        (
            "POST",
            "/api/render",
            r#"{"lights": [{"kind": "directional", "position": [0, 0, 3]}]}"#,
            400,
            "a directional light has no `position`",
        ),
        (
            "POST",
            "/api/render",
            r#"{"objects": [{"mesh": {"sphere": {"segments": 100000, "rings": 50000}}}]}"#,
            400,
            "explore renders at most 4000000",
        ),
        (
            "POST",
            "/api/render",
            r#"{"objects": [{"mesh": {"obj": "/etc/passwd"}}]}"#,
            400,
            "objects[0].mesh.obj: explore reads no file on request",
        ),
        (
            "POST",
            "/api/render",
            r#"{"aov": "colour"}"#,
            400,
            "aov: \"colour\" is not a per-term image",
        ),
        (
            "POST",
            "/api/render",
            r#"{"aov": "diffuse", "objects": [{"mesh": {"cube": {}}, "shading": "flat"}]}"#,
            400,
            "aov: object 1: per-term images come from",
        ),
        (
            "POST",
            "/api/render",
            r#"{"shader": {"frag": 3}}"#,
            400,
            "shader: invalid type",
        ),
        (
            "POST",
            "/api/render",
            r#"{"shader": {}}"#,
            400,
            "shader: give the source",
        ),
        (
            "POST",
            "/api/probe",
            r#"{"x": 3}"#,
            400,
            "y: the probe needs the pixel's",
        ),
        (
            "POST",
            "/api/probe",
            r#"{"x": 600, "y": 1}"#,
            400,
            "x, y: (600, 1) is outside the 512x512 image",
        ),
        (
            "POST",
            "/api/probe",
            r#"{"x": -1, "y": 1}"#,
            400,
            "x: expected a pixel index",
        ),
        (
            "POST",
            "/api/compile",
            r#"{"stage": "geom", "source": ""}"#,
            400,
            "stage: \"geom\" is not a stage",
        ),
        (
            "POST",
            "/api/compile",
            r#"{"source": ""}"#,
            400,
            "missing field `stage`",
        ),
        (
            "POST",
            "/api/compile",
            r#"{"stage": "frag", "source": "", "pipeline": "flat"}"#,
            400,
            "pipeline: \"flat\"",
        ),
        (
            "POST",
            "/api/grade",
            r#"{"pipeline": "phong"}"#,
            400,
            "shader: give the source",
        ),
        ("GET", "/api/nothing", "", 404, "no such page: /api/nothing"),
        (
            "GET",
            "/api/render",
            "",
            405,
            "/api/render answers POST, not GET",
        ),
        (
            "POST",
            "/api/scene",
            "{}",
            405,
            "/api/scene answers GET, not POST",
        ),
    ];
    for (method, path, body, status, message) in cases {
        let answer = if *method == "GET" {
            server.get(path)
        } else {
            server.post(path, body)
        };
        assert_eq!(
            answer.status,
            *status,
            "{method} {path} {body}: {}",
            answer.text()
        );
        let error = answer.error();
        assert!(
            error.contains(message),
            "{method} {path} {body}: {error:?} should contain {message:?}"
        );
    }
    // A body over 1 MiB: 413, without reading it all.
    let big = format!("{{\"pad\": \"{}\"}}", "x".repeat((1 << 20) + 10));
    let answer = server.post("/api/render", &big);
    assert_eq!(answer.status, 413);
    assert!(
        answer.error().contains("larger than 1 MiB"),
        "{}",
        answer.error()
    );
    // One log line per request, and the server still renders.
    let count = |log: &str| {
        log.lines()
            .filter(|l| l.starts_with("vkshade explore: "))
            .count()
    };
    let log = server.log_when(|l| count(l) > cases.len());
    assert_eq!(count(&log), cases.len() + 1, "{log}");
    assert_eq!(server.post("/api/render", "{}").status, 200);
    server.assert_no_validation_messages();
}

#[test]
fn foreign_hosts_and_cross_origin_posts_are_refused() {
    let server = Server::start(&[]);
    let port = server.port;
    let own = format!("localhost:{port}");
    assert_eq!(server.get_with("/", &[("Host", &own)]).status, 200);
    // DNS rebinding: a page of evil.example whose name now points at 127.0.0.1.
    for host in [
        format!("evil.example:{port}"),
        format!("localhost.evil.example:{port}"),
        format!("127.0.0.1:{}", port.wrapping_add(1)),
    ] {
        let answer = server.get_with("/api/scene", &[("Host", &host)]);
        assert_eq!(answer.status, 403, "{host}");
        assert!(
            answer.error().contains("is not this server"),
            "{}",
            answer.error()
        );
        let answer = server.post_with("/api/render", "{}", &[("Host", &host)]);
        assert_eq!(answer.status, 403, "{host}");
    }
    // A POST from another site's page (its fetch carries its Origin).
    for origin in ["http://evil.example", "https://localhost:1", "null"] {
        let answer = server.post_with("/api/render", "{}", &[("Origin", origin)]);
        assert_eq!(answer.status, 403, "{origin}");
        assert!(
            answer.error().contains("from another origin"),
            "{}",
            answer.error()
        );
    }
    // The page's own origin, and clients that send none, are served.
    let origin = format!("http://127.0.0.1:{port}");
    assert_eq!(
        server
            .post_with("/api/render", "{}", &[("Origin", &origin)])
            .status,
        200
    );
    let origin = format!("http://localhost:{port}");
    assert_eq!(
        server
            .post_with("/api/render", "{}", &[("Origin", &origin)])
            .status,
        200
    );
    server.assert_no_validation_messages();
}

#[test]
fn a_shader_that_never_ends_fails_its_request_and_the_next_request_works() {
    let server = Server::start(&["--gpu-timeout", "2"]);
    let small = r#"{"image": {"width": 128, "height": 128}}"#;
    let before = decode_png(&server.post("/api/render", small).body);
    // A loop that never ends. (lavapipe's loop limiter ends a loop after 65535 rounds per group
    // of pixels, so its body is made long enough that the frame would still take many minutes.)
    let endless = "#include \"interface.glsl\"\n\
        layout(location = 0) in vec3 v_position;\n\
        layout(location = 0) out vec4 out_color;\n\
        #define STEP x = sin(x) * cos(x + 1.0) + sqrt(abs(x) + 1.0);\n\
        #define STEP8 STEP STEP STEP STEP STEP STEP STEP STEP\n\
        void main() {\n\
            float x = v_position.x;\n\
            while (x < 1.0e30) {\n\
                STEP8 STEP8 STEP8 STEP8 STEP8 STEP8 STEP8 STEP8\n\
            }\n\
            out_color = vec4(x, 0.0, 0.0, 1.0);\n\
        }\n";
    let request = json!({
        "image": { "width": 128, "height": 128 },
        "shader": { "frag": endless },
    })
    .to_string();
    let started = std::time::Instant::now();
    let answer = server.post("/api/render", &request);
    let waited = started.elapsed();
    assert_eq!(answer.status, 422, "{}", answer.text());
    let error = answer.error();
    assert!(error.contains("did not finish"), "{error}");
    assert!(error.contains("the device was reopened"), "{error}");
    assert!(waited.as_secs() < 60, "the request waited {waited:?}");
    // The next request works, on the reopened device, and renders what it rendered before.
    let after = server.post("/api/render", small);
    assert_eq!(after.status, 200, "{}", after.text());
    assert!(decode_png(&after.body).pixels == before.pixels);
    let probe = server.post("/api/probe", r#"{"x": 64, "y": 64}"#);
    assert_eq!(probe.status, 200, "{}", probe.text());
    // The renderer process that ran it was ended, so its threads no longer run the shader.
    let log = server.log_when(|l| l.contains("opened the device"));
    let stopped = log
        .lines()
        .find_map(|l| l.strip_prefix("vkshade explore: stopped the renderer process "))
        .unwrap_or_else(|| panic!("no renderer process was stopped:\n{log}"));
    let pid: u32 = stopped.split_whitespace().next().unwrap().parse().unwrap();
    assert!(
        !std::path::Path::new(&format!("/proc/{pid}")).exists(),
        "the renderer process {pid} that ran the endless shader is gone"
    );
    assert!(log.contains("a new renderer process"), "{log}");
    server.assert_no_validation_messages();
}

#[test]
fn a_lost_device_or_a_timed_out_wait_fails_one_request_and_a_new_renderer_process_takes_over() {
    // Injected faults (README, Reliability): from the second submission (or wait) of each
    // renderer process on, the call fails; a new process starts counting again.
    for (fault, says) in [
        ("vkQueueSubmit2:device-lost@2", "the device was lost"),
        ("vkWaitForFences:timeout@2", "the GPU did not finish"),
    ] {
        let server = Server::start_with_env(&[], true, &[("VKSHADE_FAULT", fault)]);
        let first = server.post("/api/render", "{}");
        assert_eq!(first.status, 200, "{fault}: {}", first.text());
        let failed = server.post("/api/render", "{}");
        assert_eq!(failed.status, 504, "{fault}: {}", failed.text());
        let error = failed.error();
        assert!(error.contains(says), "{fault}: {error}");
        assert!(
            error.ends_with("the device was reopened"),
            "{fault}: {error}"
        );
        let again = server.post("/api/render", "{}");
        assert_eq!(again.status, 200, "{fault}: {}", again.text());
        assert!(again.body == first.body, "{fault}: the same image");
        server.assert_no_validation_messages();
    }
}

#[test]
fn a_scene_that_cannot_be_served_is_one_error_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[image]\nwidht = 3\n").unwrap();
    for scene in [bad, dir.path().join("missing.toml")] {
        let out = vkshade()
            .arg("explore")
            .arg(&scene)
            .args(["--port", "0"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.starts_with("vkshade: error: "), "{stderr}");
        assert!(stderr.contains(&scene.display().to_string()), "{stderr}");
        assert!(
            out.stdout.is_empty(),
            "no URL for a server that did not start"
        );
    }
    let out = vkshade()
        .args(["explore", "--listen", "example.com"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not an IP address"));
}

#[test]
fn a_scene_of_the_scene_folders_loads_by_name_and_nothing_outside_them() {
    let folder = repo_path("scenes");
    let server = Server::start(&["--scenes", folder.to_str().unwrap()]);
    let scene = server.get("/api/scene?scene=gallery%2Ftoon_sphere.toml");
    assert_eq!(scene.status, 200, "{}", scene.text());
    let scene = scene.json();
    assert_eq!(scene["name"], "gallery/toon_sphere.toml");
    assert!(
        scene["label"]
            .as_str()
            .unwrap()
            .ends_with("scenes/gallery/toon_sphere.toml"),
        "{}",
        scene["label"]
    );
    let file = std::fs::read_to_string(repo_path("scenes/gallery/toon_sphere.toml")).unwrap();
    let file: toml::Table = toml::from_str(&file).unwrap();
    let width = file["image"]["width"].as_integer().unwrap();
    assert_eq!(scene["scene"]["image"]["width"], width);
    assert_eq!(scene["resolved"]["objects"][0]["shading"], "toon");
    // A render that names the scene renders it (its size), not the start scene.
    let render = server.post(
        "/api/render",
        &json!({ "scene": "gallery/toon_sphere.toml" }).to_string(),
    );
    assert_eq!(render.status, 200, "{}", render.text());
    assert_eq!(i64::from(decode_png(&render.body).width), width);
    // … and so does the saved scene, from its own file.
    let saved = server.post(
        "/api/save",
        &json!({ "scene": "gallery/toon_sphere.toml" }).to_string(),
    );
    assert!(
        saved.text().contains("toon_sphere.toml"),
        "{}",
        saved.text()
    );

    for (query, status, words) in [
        ("scene=..%2FCargo.toml", 400, "relative to a scene folder"),
        (
            "scene=%2Fetc%2Fpasswd.toml",
            400,
            "relative to a scene folder",
        ),
        (
            "scene=gallery/../../Cargo.toml",
            400,
            "relative to a scene folder",
        ),
        (
            "scene=gallery/model_matrix_normals.vert",
            400,
            "only scene files",
        ),
        ("scene=nothing.toml", 404, "no such scene"),
        ("colour=1", 400, "unknown query key"),
    ] {
        let answer = server.get(&format!("/api/scene?{query}"));
        assert_eq!(answer.status, status, "{query}: {}", answer.text());
        let error = answer.error();
        assert!(error.contains(words), "{query}: {error}");
        assert!(!error.contains("[package]"), "{error}");
    }
    let render = server.post(
        "/api/render",
        &json!({ "scene": "../Cargo.toml" }).to_string(),
    );
    assert_eq!(render.status, 400, "{}", render.text());
    let render = server.post("/api/render", &json!({ "scene": 3 }).to_string());
    assert_eq!(render.status, 400, "{}", render.text());
    server.assert_no_validation_messages();
}

#[test]
fn the_course_pages_are_served_and_renders_carry_the_scene_s_tips() {
    let server = Server::start(&[]);
    let page = server.get("/docs/specular.md");
    assert_eq!(page.status, 200);
    assert!(
        page.content_type.starts_with("text/plain"),
        "{}",
        page.content_type
    );
    assert_eq!(
        page.text(),
        std::fs::read_to_string(repo_path("docs/specular.md")).unwrap()
    );
    for path in ["/docs/../Cargo.toml", "/docs/ci.md", "/docs/"] {
        assert_eq!(server.get(path).status, 404, "{path}");
    }
    // n = 200 breaks the notes' tip n in [0, 100]: the render says so, in ASCII JSON.
    let render = server.post(
        "/api/render",
        &json!({ "materials": { "orange": { "shininess": 200 } } }).to_string(),
    );
    assert_eq!(render.status, 200, "{}", render.text());
    let tips: Value = serde_json::from_str(render.header("X-Scene-Tips").expect("tips")).unwrap();
    let orange = tips
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["material"] == "orange")
        .unwrap_or_else(|| panic!("{tips}"));
    assert_eq!(orange["objects"], json!([0]));
    assert!(
        orange["tips"].as_array().unwrap().iter().any(|t| t
            .as_str()
            .unwrap()
            .starts_with("shininess n = 200 is outside [0, 100]")),
        "{tips}"
    );
    let render = server.post(
        "/api/render",
        &json!({ "materials": { "orange": { "shininess": 50, "ka": [0.1, 0.1, 0.1], "kd": [0.5, 0.5, 0.5], "ks": [0.3, 0.3, 0.3] } } })
            .to_string(),
    );
    assert_eq!(render.header("X-Scene-Tips"), Some("[]"));
    server.assert_no_validation_messages();
}

#[test]
fn every_parse_error_of_a_submitted_shader_is_reported_on_its_line() {
    let server = Server::start(&[]);
    let source = "#include \"interface.glsl\"\nlayout(location = 0) out vec4 out_color;\n\
                  void main() {\n    float a = unknown_one;\n    float b = 1.0;\n    float c = unknown_two;\n\
                  out_color = vec4(a, b, c, 1.0);\n}\n";
    let answer = server.post(
        "/api/compile",
        &json!({ "stage": "frag", "source": source }).to_string(),
    );
    let answer = answer.json();
    assert_eq!(answer["ok"], false, "{answer}");
    let lines: Vec<u64> = answer["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|d| d["line"].as_u64())
        .collect();
    assert!(lines.contains(&4) && lines.contains(&6), "{answer}");
    server.assert_no_validation_messages();
}
