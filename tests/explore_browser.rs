//! The explore page in a real browser: headless Chromium driven through WebDriver
//! (chromedriver), as a person uses it: move the shininess slider and see the image change, save
//! the scene and have `vkshade render` draw the same image, click a pixel and read the probe's
//! numbers, drag the split view's divider, type a shader with an error and see it marked on its
//! line, shade the view with a shader and grade it.
//!
//! Needs Debian's `chromium` and `chromium-driver` (`.ci/run` installs them); without them each
//! test says so and passes without running. `VKSHADE_SCREENSHOTS=1` writes the README's
//! screenshots into `docs/screenshots/`; every run writes them under
//! `target/explore-screenshots/`.

mod common;
mod explore_server;

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use base64::Engine as _;
use common::repo_path;
use explore_server::{Server, agent, decode_png, render_with_vkshade};
use serde_json::{Value, json};

/// WebDriver's key for element references.
const ELEMENT: &str = "element-6066-11e4-a52e-4f735466cecf";
const ARROW_RIGHT: &str = "\u{E014}";

/// An executable on PATH.
fn on_path(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|dir| dir.join(name))
            .find(|p| p.is_file())
    })
}

/// A headless Chromium session through chromedriver; both end when it is dropped.
struct Browser {
    driver: Child,
    url: String,
    session: String,
    agent: ureq::Agent,
    downloads: tempfile::TempDir,
    _profile: tempfile::TempDir,
}

impl Browser {
    /// `None`, after saying why, where Chromium or chromedriver is not installed.
    fn start() -> Option<Browser> {
        let (Some(chromium), Some(chromedriver)) = (on_path("chromium"), on_path("chromedriver"))
        else {
            eprintln!(
                "SKIPPED: the browser tests need Chromium and chromedriver \
                 (apt-get install chromium chromium-driver; .ci/run installs them)"
            );
            return None;
        };
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("a free port")
            .port();
        let driver = Command::new(chromedriver)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start chromedriver");
        let url = format!("http://127.0.0.1:{port}");
        let agent = agent();
        let deadline = Instant::now() + Duration::from_secs(60);
        while agent.get(&format!("{url}/status")).call().is_err() {
            assert!(Instant::now() < deadline, "chromedriver did not start");
            std::thread::sleep(Duration::from_millis(100));
        }
        let profile = tempfile::tempdir().unwrap();
        let downloads = tempfile::tempdir().unwrap();
        let capabilities = json!({
            "capabilities": { "alwaysMatch": {
                "browserName": "chrome",
                "goog:chromeOptions": {
                    "binary": chromium,
                    "args": [
                        "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                        "--no-first-run", "--disable-background-networking",
                        "--disable-component-update", "--disable-sync",
                        "--window-size=1400,1400",
                        format!("--user-data-dir={}", profile.path().display()),
                    ],
                    "prefs": {
                        "download.default_directory": downloads.path(),
                        "download.prompt_for_download": false,
                    },
                },
            } }
        });
        let mut browser = Browser {
            driver,
            url,
            session: String::new(),
            agent,
            downloads,
            _profile: profile,
        };
        let created = browser.call("POST", "/session", capabilities);
        browser.session = created["sessionId"]
            .as_str()
            .unwrap_or_else(|| panic!("no session: {created}"))
            .to_string();
        // Headless Chromium saves downloads only when told where.
        browser.command(
            "POST",
            "/goog/cdp/execute",
            json!({ "cmd": "Browser.setDownloadBehavior", "params": {
                "behavior": "allow", "downloadPath": browser.downloads.path() } }),
        );
        Some(browser)
    }

    /// A WebDriver request; its `value`.
    fn call(&self, method: &str, path: &str, body: Value) -> Value {
        let url = format!("{}{path}", self.url);
        let response = match method {
            "GET" => self.agent.get(&url).call(),
            "DELETE" => self.agent.delete(&url).call(),
            _ => self
                .agent
                .post(&url)
                .header("Content-Type", "application/json")
                .send(body.to_string()),
        };
        let mut response = response.expect("chromedriver answers");
        let status = response.status().as_u16();
        let text = response.body_mut().read_to_string().unwrap_or_default();
        let value: Value = serde_json::from_str(&text).unwrap_or(Value::Null);
        assert!(status < 400, "WebDriver {method} {path}: {status} {text}");
        value["value"].clone()
    }

    /// A request to the session.
    fn command(&self, method: &str, path: &str, body: Value) -> Value {
        self.call(method, &format!("/session/{}{path}", self.session), body)
    }

    fn goto(&self, url: &str) {
        self.command("POST", "/url", json!({ "url": url }));
    }

    fn run(&self, script: &str) -> Value {
        self.command(
            "POST",
            "/execute/sync",
            json!({ "script": script, "args": [] }),
        )
    }

    /// Waits until `condition` (a JavaScript expression) is true; panics with `what` after 60 s.
    fn wait_for(&self, condition: &str, what: &str) {
        let deadline = Instant::now() + Duration::from_secs(60);
        while self.run(&format!("return !!({condition});")) != Value::Bool(true) {
            let error = self.run("return window.explore ? window.explore.lastError : null;");
            assert!(
                Instant::now() < deadline,
                "waited 60 s for {what} ({condition}); the page's last error: {error}"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    fn find(&self, css: &str) -> String {
        let found = self.command(
            "POST",
            "/element",
            json!({ "using": "css selector", "value": css }),
        );
        found[ELEMENT].as_str().expect("an element").to_string()
    }

    fn click(&self, css: &str) {
        let element = self.find(css);
        self.command("POST", &format!("/element/{element}/click"), json!({}));
    }

    fn type_into(&self, css: &str, text: &str) {
        let element = self.find(css);
        self.command(
            "POST",
            &format!("/element/{element}/value"),
            json!({ "text": text }),
        );
    }

    fn clear(&self, css: &str) {
        let element = self.find(css);
        self.command("POST", &format!("/element/{element}/clear"), json!({}));
    }

    /// The PNG a view of the page shows (`left` or `right`), as the server sent it.
    fn shown_png(&self, side: &str) -> Vec<u8> {
        let script = format!(
            "const done = arguments[arguments.length - 1];
             const reader = new FileReader();
             reader.onload = () => done(reader.result);
             reader.readAsDataURL(window.explore.images[{side:?}]);"
        );
        let url = self.command(
            "POST",
            "/execute/async",
            json!({ "script": script, "args": [] }),
        );
        let data = url.as_str().expect("a data URL");
        base64::engine::general_purpose::STANDARD
            .decode(&data[data.find(',').expect("base64 data") + 1..])
            .expect("base64")
    }

    /// A screenshot of the page, under target/ and (with VKSHADE_SCREENSHOTS=1) for the README.
    fn screenshot(&self, name: &str) {
        let data = self.command("GET", "/screenshot", Value::Null);
        let png = base64::engine::general_purpose::STANDARD
            .decode(data.as_str().expect("base64"))
            .expect("a PNG");
        let mut dirs = vec![repo_path("target/explore-screenshots")];
        if std::env::var("VKSHADE_SCREENSHOTS").is_ok_and(|v| v == "1") {
            dirs.push(repo_path("docs/screenshots"));
        }
        for dir in dirs {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(dir.join(name), &png).unwrap();
        }
    }

    /// The first file that appears in the downloads folder, once complete.
    fn downloaded(&self) -> PathBuf {
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            let done: Vec<PathBuf> = std::fs::read_dir(self.downloads.path())
                .unwrap()
                .flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|e| e == "toml"))
                .collect();
            if let Some(file) = done.into_iter().next() {
                return file;
            }
            assert!(Instant::now() < deadline, "nothing was downloaded");
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        if !self.session.is_empty() {
            let url = format!("{}/session/{}", self.url, self.session);
            let _ = self.agent.delete(&url).call();
        }
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

/// The page of a fresh server, once it shows its first image.
fn open_page(args: &[&str]) -> Option<(Server, Browser)> {
    open_page_with(args, true)
}

/// [`open_page`], with the validation layer on or (for timings) off.
fn open_page_with(args: &[&str], validation: bool) -> Option<(Server, Browser)> {
    let browser = Browser::start()?;
    let server = Server::start_with(args, validation);
    browser.goto(&format!("{}/", server.base));
    browser.wait_for(
        "window.explore && window.explore.renders >= 1",
        "the first image",
    );
    Some((server, browser))
}

#[test]
fn the_shininess_slider_changes_the_image_and_the_saved_scene_renders_the_same() {
    let Some((server, browser)) = open_page(&[]) else {
        return;
    };
    let before = decode_png(&browser.shown_png("left"));
    // Eight steps to the right on the shininess slider, as the keyboard moves it.
    browser.type_into("#shininess", &ARROW_RIGHT.repeat(8));
    browser.wait_for(
        "window.explore.shown.left && window.explore.shown.left.materials.orange.shininess === 40",
        "the image of n = 40",
    );
    assert_eq!(
        browser.run("return document.getElementById('shininess-num').value;"),
        "40"
    );
    let after = decode_png(&browser.shown_png("left"));
    let changed = before
        .pixels
        .iter()
        .zip(&after.pixels)
        .filter(|(a, b)| a != b)
        .count();
    assert!(changed > 100, "{changed} pixels changed");

    // A burst of 40 steps: the last one wins, with one request in flight at a time and no queue
    // of stale ones (each change waits for the answer to the one before it, then only the
    // newest is sent).
    let (inputs, sent) = (
        browser
            .run("return window.explore.inputs;")
            .as_u64()
            .unwrap(),
        browser.run("return window.explore.sent;").as_u64().unwrap(),
    );
    browser.type_into("#shininess", &ARROW_RIGHT.repeat(40));
    browser.wait_for(
        "window.explore.shown.left.materials.orange.shininess === 80",
        "the image of n = 80",
    );
    let inputs = browser
        .run("return window.explore.inputs;")
        .as_u64()
        .unwrap()
        - inputs;
    let sent = browser.run("return window.explore.sent;").as_u64().unwrap() - sent;
    assert_eq!(inputs, 40);
    assert!(sent <= inputs, "{sent} requests for {inputs} changes");
    assert_eq!(browser.run("return window.explore.maxInFlight.left;"), 1);
    let eighty = decode_png(&browser.shown_png("left"));
    assert!(eighty.pixels != after.pixels);
    // Back to n = 40 by typing it into the field beside the slider.
    browser.clear("#shininess-num");
    browser.type_into("#shininess-num", "40");
    browser.wait_for(
        "window.explore.shown.left.materials.orange.shininess === 40",
        "the image of n = 40 again",
    );
    assert!(decode_png(&browser.shown_png("left")).pixels == after.pixels);

    browser.click("#save");
    let saved = browser.downloaded();
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(text.contains("shininess = 40"), "{text}");
    let rendered = render_with_vkshade(&saved);
    assert!(
        rendered.pixels == after.pixels,
        "vkshade render of the saved scene is the image the page shows"
    );

    // How long a change took to reach the screen here (reported, not judged).
    let timings = browser.run("return window.explore.timings;");
    eprintln!("explore page timings (validation on, debug or release as built): {timings}");
    server.assert_no_validation_messages();
}

#[test]
fn clicking_a_pixel_shows_the_equation_there_and_the_split_view_divides() {
    let Some((server, browser)) = open_page(&[]) else {
        return;
    };
    // The centre of the image: the middle of the sphere.
    browser.click("#image-left");
    browser.wait_for(
        "window.explore.probes >= 1",
        "the probe of the clicked pixel",
    );
    let probe = browser.run("return window.explore.lastProbe;");
    // The element's centre, in whole CSS pixels, is within a pixel of the image's.
    for key in ["x", "y"] {
        let at = probe[key].as_i64().unwrap();
        assert!((at - 256).abs() <= 1, "{key} = {at}");
    }
    assert_eq!(
        browser.run("return document.getElementById('probe-where').textContent;"),
        format!("({}, {})", probe["x"], probe["y"])
    );
    assert_eq!(probe["covered"], true);
    for i in 0..3 {
        let d = probe["difference"]["color"][i].as_f64().unwrap();
        assert!(d.abs() <= 1e-4, "{probe}");
    }
    // The numbers are on the page, term by term.
    let text = browser
        .run("return document.getElementById('probe-body').textContent;")
        .as_str()
        .unwrap()
        .to_string();
    for label in [
        "N·L",
        "R·V",
        "f_rad",
        "f_ang",
        "k_d I_l (N·L)",
        "reference (f64)",
        "GPU − reference",
    ] {
        assert!(text.contains(label), "{label} in {text}");
    }
    for value in [
        "fmt(window.explore.lastProbe.lights[0].n_dot_l)",
        "fmt(window.explore.lastProbe.P)",
        "fmt(window.explore.lastProbe.reference.sum, 4)",
    ] {
        let shown = browser.run(&format!("return {value};"));
        assert!(text.contains(shown.as_str().unwrap()), "{shown} in {text}");
    }
    assert_eq!(
        browser.run("return document.querySelectorAll('#probe td.off').length;"),
        0,
        "every GPU − reference cell is within 1e-4 on a Phong sphere"
    );

    // Split view: Gouraud | Phong, then drag the divider to the left.
    browser.click("#split");
    browser.wait_for(
        "window.explore.shown.right && window.explore.shown.right.objects[0].shading === 'phong' \
         && window.explore.shown.left.objects[0].shading === 'gouraud'",
        "both halves",
    );
    let divider = browser.find("#divider");
    let actions = json!({ "actions": [{
        "type": "pointer", "id": "mouse", "parameters": { "pointerType": "mouse" },
        "actions": [
            { "type": "pointerMove", "origin": { (ELEMENT): divider }, "x": 0, "y": 0 },
            { "type": "pointerDown", "button": 0 },
            { "type": "pointerMove", "origin": "pointer", "x": -110, "y": 0, "duration": 200 },
            { "type": "pointerUp", "button": 0 },
        ],
    }] });
    browser.command("POST", "/actions", actions);
    let at = browser
        .run("return window.explore.splitAt;")
        .as_f64()
        .unwrap();
    assert!(at > 0.1 && at < 0.4, "the divider moved to {at}");
    let clip = browser.run("return document.getElementById('image-right').style.clipPath;");
    assert!(clip.as_str().unwrap().starts_with("inset("), "{clip}");
    // Probe the right half: Phong again; then a pixel of the left half, Gouraud.
    browser.run(
        "const img = document.getElementById('image-left');
         const box = img.getBoundingClientRect();
         document.getElementById('viewport').dispatchEvent(new MouseEvent('click',
           { clientX: box.left + box.width * 0.2, clientY: box.top + box.height * 0.5, bubbles: true }));",
    );
    browser.wait_for(
        "window.explore.lastProbe.x === 102 && window.explore.lastProbe.object \
         && window.explore.lastProbe.object.shading === 'gouraud'",
        "the probe of the Gouraud half",
    );
    let probe = browser.run("return window.explore.lastProbe;");
    let off = (0..3)
        .map(|i| probe["difference"]["color"][i].as_f64().unwrap().abs())
        .fold(0.0, f64::max);
    assert!(
        off > 1e-4,
        "Gouraud's interpolated shade is not the equation here: {probe}"
    );
    browser.screenshot("explore.png");
    server.assert_no_validation_messages();
}

#[test]
fn a_shader_with_an_error_is_marked_on_its_line_and_a_good_one_shades_the_view() {
    let Some((server, browser)) = open_page(&[]) else {
        return;
    };
    let broken = "#include \"interface.glsl\"\n\
                  layout(location = 0) out vec4 out_color;\n\
                  \n\
                  void main() {\n\
                  vec3 c = vec3(1.0, 0.0, 0.0) +;\n\
                  out_color = vec4(c, 1.0);\n\
                  }\n";
    browser.clear("#source");
    browser.type_into("#source", broken);
    browser.click("#compile");
    browser.wait_for("window.explore.compiles >= 1", "the compiler's answer");
    let diagnostics = browser.run("return window.explore.lastDiagnostics;");
    assert_eq!(diagnostics[0]["line"], 5, "{diagnostics}");
    assert_eq!(
        browser.run("return document.querySelector('#gutter [data-line=\"5\"]').className;"),
        "err"
    );
    assert_eq!(
        browser.run("return document.querySelector('#marks [data-line=\"5\"]').className;"),
        "err"
    );
    assert_eq!(
        browser.run("return document.querySelectorAll('#gutter .err').length;"),
        1
    );
    let listed = browser.run("return document.getElementById('diagnostics').textContent;");
    assert!(
        listed.as_str().unwrap().contains("shader.frag:5:"),
        "{listed}"
    );
    browser.screenshot("explore-editor.png");

    // Mended: a shader of one colour, which then shades the view.
    browser.clear("#source");
    browser.type_into(
        "#source",
        "#include \"interface.glsl\"\nlayout(location = 0) out vec4 out_color;\n\
         void main() { out_color = vec4(1.0, 0.0, 0.0, 1.0); }\n",
    );
    browser.click("#compile");
    browser.wait_for(
        "window.explore.compiles >= 2 && window.explore.lastDiagnostics.length === 0",
        "a clean compile",
    );
    assert_eq!(
        browser.run("return document.querySelectorAll('#gutter .err').length;"),
        0
    );
    browser.click("#use-shader");
    browser.wait_for(
        "window.explore.shown.left && window.explore.shown.left.shader",
        "the view shaded by the shader",
    );
    let red = decode_png(&browser.shown_png("left"));
    assert_eq!(red.at(256, 256), [255, 0, 0, 255]);

    browser.click("#grade");
    browser.wait_for("window.explore.grades >= 1", "the grades");
    let verdicts = browser.run(
        "return [...document.querySelectorAll('#grade-results .scene')].map(s => s.textContent);",
    );
    let verdicts = verdicts.as_array().unwrap();
    assert_eq!(
        verdicts.len(),
        vkshade::grade::BUILTIN_SCENES.len(),
        "{verdicts:?}"
    );
    assert!(
        verdicts
            .iter()
            .all(|v| v.as_str().unwrap().starts_with("FAIL")),
        "{verdicts:?}"
    );
    // Each failing scene: reference | yours | difference, and the signed difference.
    assert_eq!(
        browser
            .run("return document.querySelectorAll('#grade-results img').length;")
            .as_u64(),
        Some(2 * verdicts.len() as u64)
    );
    server.assert_no_validation_messages();
}

/// The time from a step of the shininess slider to its image on the page, in headless Chromium,
/// at 512² on the example sphere (Phong, 2 lights, S = 64), the validation layer off: measured
/// and printed, not judged (README, "vkshade explore"). Run it with
/// `cargo test --release --test explore_browser -- --ignored --nocapture slider_to_image`.
#[test]
#[ignore]
fn slider_to_image_time_in_the_browser() {
    let Some((_server, browser)) = open_page_with(&[], false) else {
        return;
    };
    browser.run("window.explore.timings = [];");
    for step in 1..=60 {
        browser.type_into("#shininess", ARROW_RIGHT);
        browser.wait_for(
            &format!(
                "window.explore.shown.left.materials.orange.shininess === {}",
                32 + step
            ),
            "the image of the step",
        );
    }
    let timings = browser.run("return window.explore.timings;");
    let column = |key: &str| {
        let mut v: Vec<f64> = timings
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t[key].as_f64().unwrap())
            .collect();
        v.sort_by(f64::total_cmp);
        format!(
            "median {:.1} ms, p90 {:.1} ms, max {:.1} ms ({} images)",
            v[v.len() / 2],
            v[v.len() * 9 / 10],
            v[v.len() - 1],
            v.len()
        )
    };
    println!(
        "headless Chromium, 512x512, Phong, 2 lights, S = 64, one slider step at a time:\n  \
         slider step to image shown: {}\n  request to answer: {}\n  X-Frame-Time-Ms: {}",
        column("input_to_image_ms"),
        column("round_trip_ms"),
        column("frame_ms")
    );
}

/// The page at `path` (`/?scene=…`) of a fresh server, once it shows its first image.
fn open_page_at(args: &[&str], path: &str) -> Option<(Server, Browser)> {
    let browser = Browser::start()?;
    let server = Server::start_with(args, true);
    browser.goto(&format!("{}{path}", server.base));
    browser.wait_for(
        "window.explore && window.explore.renders >= 1",
        "the first image",
    );
    Some((server, browser))
}

/// A mouse drag on `element` from its centre by (dx, dy) CSS pixels.
fn drag(browser: &Browser, css: &str, dx: i64, dy: i64) {
    let element = browser.find(css);
    let actions = json!({ "actions": [{
        "type": "pointer", "id": "mouse", "parameters": { "pointerType": "mouse" },
        "actions": [
            { "type": "pointerMove", "origin": { (ELEMENT): element }, "x": 0, "y": 0 },
            { "type": "pointerDown", "button": 0 },
            { "type": "pointerMove", "origin": "pointer", "x": dx / 2, "y": dy / 2, "duration": 100 },
            { "type": "pointerMove", "origin": "pointer", "x": dx - dx / 2, "y": dy - dy / 2, "duration": 100 },
            { "type": "pointerUp", "button": 0 },
        ],
    }] });
    browser.command("POST", "/actions", actions);
}

/// Sets a number field beside a slider to `value`, as a person types it.
fn set_field(browser: &Browser, css: &str, value: &str) {
    browser.clear(css);
    browser.type_into(css, value);
}

#[test]
fn a_scene_link_loads_that_scene_and_the_probe_links_to_the_term_s_course_page() {
    let Some((server, browser)) = open_page_at(&[], "/?scene=gallery/toon_sphere.toml") else {
        return;
    };
    assert_eq!(
        browser.run("return window.explore.scene;"),
        "gallery/toon_sphere.toml"
    );
    browser.wait_for(
        "window.explore.shown.left && window.explore.shown.left.scene === 'gallery/toon_sphere.toml'",
        "the scene's image",
    );
    let label = browser.run("return document.getElementById('scene-label').textContent;");
    assert!(
        label
            .as_str()
            .unwrap()
            .ends_with("gallery/toon_sphere.toml"),
        "{label}"
    );
    let file = std::fs::read_to_string(repo_path("scenes/gallery/toon_sphere.toml")).unwrap();
    let file: toml::Table = toml::from_str(&file).unwrap();
    let image = decode_png(&browser.shown_png("left"));
    assert_eq!(
        i64::from(image.width),
        file["image"]["width"].as_integer().unwrap()
    );
    // The toon controls show for a toon object.
    assert_eq!(
        browser.run("return document.getElementById('toon').hidden;"),
        false
    );
    // Probe the middle of the image: the sphere; its terms link to their course pages.
    browser.click("#image-left");
    browser.wait_for("window.explore.probes >= 1", "the probe");
    let links = browser.run(
        "return [...document.querySelectorAll('#probe-body a.doc')].map(a => a.getAttribute('href'));",
    );
    let links: Vec<String> = links
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_str().unwrap().to_string())
        .collect();
    for wanted in [
        "/docs/toon.md#two-tones-and-a-highlight",
        "/docs/phong-model.md#diffuse-k_d-i_l-nl",
        "/docs/specular.md#the-shininess-n",
    ] {
        assert!(links.iter().any(|l| l == wanted), "{wanted} in {links:?}");
    }
    // Every link leads to a page the server serves, and to a heading of it.
    let docs = browser.run("return window.explore.DOCS;");
    for (key, entry) in docs.as_object().unwrap() {
        let page = entry[0].as_str().unwrap();
        let answer = server.get(&format!("/docs/{page}"));
        assert_eq!(answer.status, 200, "{key}: {page}");
        if let Some(heading) = entry[1].as_str() {
            assert!(
                answer
                    .text()
                    .lines()
                    .any(|l| l.trim_start_matches('#').trim() == heading && l.starts_with('#')),
                "{key}: no heading \"{heading}\" in {page}"
            );
        }
    }
    // A name outside the scene folders is refused, on the page too.
    browser.goto(&format!("{}/?scene=../Cargo.toml", server.base));
    browser.wait_for("window.explore && window.explore.lastError", "the refusal");
    let error = browser.run("return window.explore.lastError;");
    assert!(
        error
            .as_str()
            .unwrap()
            .contains("relative to a scene folder"),
        "{error}"
    );
    server.assert_no_validation_messages();
}

#[test]
fn the_camera_orbits_by_dragging_and_its_distance_background_and_toon_tones_are_controls() {
    let Some((server, browser)) = open_page(&[]) else {
        return;
    };
    let before = decode_png(&browser.shown_png("left"));
    // Drag the image to the right: the camera orbits its target at the same distance, and the
    // drag probes no pixel.
    drag(&browser, "#image-left", 120, -40);
    browser.wait_for("window.explore.orbits >= 1", "the orbit");
    browser.wait_for(
        "window.explore.shown.left.camera && window.explore.shown.left.camera.eye \
         && JSON.stringify(window.explore.shown.left.camera.eye) === JSON.stringify(window.explore.doc.camera.eye)",
        "the image of the orbited camera",
    );
    let eye = browser.run("return window.explore.shown.left.camera.eye;");
    let eye: Vec<f64> = (0..3).map(|i| eye[i].as_f64().unwrap()).collect();
    let distance = eye.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!((distance - 3.0).abs() < 1e-4, "{eye:?}");
    assert!(eye[0].abs() > 0.3, "the eye moved sideways: {eye:?}");
    assert_eq!(browser.run("return window.explore.probes;"), 0);
    let orbited = decode_png(&browser.shown_png("left"));
    assert!(orbited.pixels != before.pixels, "the view changed");

    // Distance 6: the sphere is smaller.
    set_field(&browser, "#distance-num", "6");
    browser.wait_for(
        "Math.abs(Math.hypot(...window.explore.shown.left.camera.eye) - 6) < 1e-4",
        "the image at distance 6",
    );
    let far = decode_png(&browser.shown_png("left"));
    let covered = |image: &vkshade::image::Srgb8Image| {
        image
            .pixels
            .iter()
            .filter(|p| p[0] > 10 || p[1] > 10 || p[2] > 10)
            .count()
    };
    assert!(
        covered(&far) * 3 < covered(&orbited),
        "{} then {}",
        covered(&orbited),
        covered(&far)
    );

    // A white background, and toon shading: its black outline shows on it.
    for channel in ["r", "g", "b"] {
        set_field(&browser, &format!("#background-{channel}-num"), "1");
    }
    browser.run(
        "const m = document.getElementById('method'); m.value = 'toon'; \
         m.dispatchEvent(new Event('change'));",
    );
    browser.wait_for(
        "window.explore.shown.left.image && window.explore.shown.left.image.background[2] === 1 \
         && window.explore.shown.left.objects[0].shading === 'toon'",
        "the toon image on white",
    );
    let toon = decode_png(&browser.shown_png("left"));
    assert_eq!(toon.at(2, 2), [255, 255, 255, 255]);
    let black = toon
        .pixels
        .iter()
        .filter(|p| p[0] < 20 && p[1] < 20 && p[2] < 20)
        .count();
    assert!(black > 100, "{black} outline pixels");
    assert_eq!(
        browser.run("return document.getElementById('toon').hidden;"),
        false
    );
    // The toon threshold and the light tone are controls of the material.
    set_field(&browser, "#toon-threshold-num", "0.9");
    for channel in ["r", "g", "b"] {
        set_field(&browser, &format!("#toon-light-{channel}-num"), "0");
    }
    browser.wait_for(
        "window.explore.shown.left.materials.orange.toon_threshold === 0.9 \
         && JSON.stringify(window.explore.shown.left.materials.orange.toon_colors?.[1]) === '[0,0,0]'",
        "the image of the new tones",
    );
    let toned = decode_png(&browser.shown_png("left"));
    assert!(toned.pixels != toon.pixels);
    server.assert_no_validation_messages();
}

#[test]
fn the_notes_tips_show_beside_the_sliders_they_concern() {
    let Some((server, browser)) = open_page(&[]) else {
        return;
    };
    set_field(&browser, "#shininess-num", "200");
    browser.wait_for(
        "window.explore.shown.left.materials.orange.shininess === 200 \
         && window.explore.tips.some(t => t.tips.some(s => s.startsWith('shininess')))",
        "the tip about n",
    );
    let tips = browser.run("return document.getElementById('material-tips').textContent;");
    assert!(
        tips.as_str()
            .unwrap()
            .contains("shininess n = 200 is outside [0, 100]"),
        "{tips}"
    );
    assert_eq!(
        browser.run("return document.getElementById('material-tips').hidden;"),
        false
    );
    assert_eq!(
        browser.run(
            "return document.getElementById('shininess').closest('.row').classList.contains('tip-warn');"
        ),
        true
    );
    set_field(&browser, "#shininess-num", "50");
    browser.wait_for(
        "window.explore.shown.left.materials.orange.shininess === 50 \
         && !window.explore.tips.some(t => t.tips.some(s => s.startsWith('shininess')))",
        "no tip about n",
    );
    assert_eq!(
        browser.run(
            "return document.getElementById('shininess').closest('.row').classList.contains('tip-warn');"
        ),
        false
    );
    server.assert_no_validation_messages();
}

#[test]
fn the_editor_marks_every_error_highlights_glsl_and_wraps_long_lines() {
    let Some((server, browser)) = open_page(&[]) else {
        return;
    };
    let long = format!("    // {}", "a long comment ".repeat(20));
    let source = format!(
        "#include \"interface.glsl\"\nlayout(location = 0) out vec4 out_color;\n\
         void main() {{\n    float a = unknown_one;\n{long}\n    float c = unknown_two;\n\
         out_color = vec4(a, 1.0, c, 1.0);\n}}\n"
    );
    browser.clear("#source");
    browser.type_into("#source", &source);
    browser.click("#compile");
    browser.wait_for("window.explore.compiles >= 1", "the compiler's answer");
    let marked = browser.run(
        "return [...document.querySelectorAll('#gutter .err')].map(e => Number(e.dataset.line));",
    );
    assert_eq!(marked, json!([4, 6]), "both errors are marked");
    let listed = browser.run("return document.querySelectorAll('#diagnostics li').length;");
    assert!(listed.as_u64().unwrap() >= 2, "{listed}");
    // Highlighting: types, comments and the preprocessor in their own colours, the text the same.
    for (class, text) in [
        ("tok-type", "float"),
        ("tok-pp", "#include \"interface.glsl\""),
        ("tok-com", long.trim_start()),
        ("tok-num", "1.0"),
    ] {
        let found = browser.run(&format!(
            "return [...document.querySelectorAll('#marks .{class}')].some(e => e.textContent === {text:?});"
        ));
        assert_eq!(found, true, "{class}: {text}");
    }
    assert_eq!(
        browser.run(
            "return [...document.getElementById('marks').children].map(d => d.textContent.replace(/\\u200b/g, '')).join('\\n');"
        ),
        browser.run("return document.getElementById('source').value;")
    );
    // The long line wraps: nothing is cut off, and its line number is as tall as it is.
    let source = browser
        .run("const s = document.getElementById('source'); return [s.scrollWidth, s.clientWidth];");
    assert!(
        source[0].as_f64().unwrap() <= source[1].as_f64().unwrap() + 1.0,
        "the text is wider than its box: {source}"
    );
    let heights = browser.run(
        "const m = document.querySelector('#marks [data-line=\"5\"]').getBoundingClientRect();
         const g = document.querySelector('#gutter [data-line=\"5\"]').getBoundingClientRect();
         const next = document.querySelector('#gutter [data-line=\"6\"]').getBoundingClientRect();
         const nextMark = document.querySelector('#marks [data-line=\"6\"]').getBoundingClientRect();
         return [m.height, g.height, next.top - g.top, nextMark.top - m.top];",
    );
    let h: Vec<f64> = (0..4).map(|i| heights[i].as_f64().unwrap()).collect();
    assert!(h[0] > 30.0, "the long line wraps: {h:?}");
    assert!(
        (h[0] - h[1]).abs() < 0.5 && (h[2] - h[3]).abs() < 0.5,
        "{h:?}"
    );
    browser.screenshot("explore-editor-errors.png");
    server.assert_no_validation_messages();
}

#[test]
fn at_1280_pixels_the_split_selectors_show_their_methods_whole() {
    let Some((server, browser)) = open_page(&[]) else {
        return;
    };
    browser.command(
        "POST",
        "/window/rect",
        json!({ "width": 1280, "height": 900 }),
    );
    browser.wait_for("window.innerWidth <= 1280", "the narrower window");
    let fits = browser.run(
        "const canvas = document.createElement('canvas').getContext('2d');
         const panel = document.getElementById('controls').getBoundingClientRect();
         return ['split-left', 'split-right'].map(id => {
           const s = document.getElementById(id);
           canvas.font = getComputedStyle(s).font;
           const widest = Math.max(...[...s.options].map(o => canvas.measureText(o.text).width));
           const box = s.getBoundingClientRect();
           return { id, widest, room: s.clientWidth - 24, inside: box.right <= panel.right && box.left >= panel.left };
         });",
    );
    for select in fits.as_array().unwrap() {
        assert!(
            select["widest"].as_f64().unwrap() <= select["room"].as_f64().unwrap(),
            "{select}"
        );
        assert_eq!(select["inside"], true, "{select}");
    }
    // Nothing of the page lies beyond the window's right edge (the editor's buttons included).
    let widths = browser.run(
        "return [document.documentElement.scrollWidth, window.innerWidth,
                 Math.max(...[...document.querySelectorAll('#editor-pane button, #editor-pane label, #controls select')]
                   .map(e => e.getBoundingClientRect().right))];",
    );
    let w: Vec<f64> = (0..3).map(|i| widths[i].as_f64().unwrap()).collect();
    assert!(
        w[0] <= w[1] && w[2] <= w[1],
        "the page is wider than the window: {w:?}"
    );
    browser.screenshot("explore-1280.png");
    server.assert_no_validation_messages();
}

#[test]
fn the_per_term_images_have_a_colour_legend() {
    let Some((server, browser)) = open_page(&[]) else {
        return;
    };
    assert_eq!(
        browser.run("return document.getElementById('legend').hidden;"),
        true
    );
    let choose = |aov: &str| {
        browser.run(&format!(
            "const a = document.getElementById('aov'); a.value = {aov:?}; \
             a.dispatchEvent(new Event('change'));"
        ));
        browser.wait_for(
            &format!("window.explore.shown.left.aov === {aov:?}"),
            "the per-term image",
        );
        assert_eq!(
            browser.run("return document.getElementById('legend').hidden;"),
            false,
            "{aov}"
        );
        browser
            .run("return document.getElementById('legend').textContent;")
            .as_str()
            .unwrap()
            .to_string()
    };
    for (aov, words) in [
        ("n_dot_l", "N·L of the first light"),
        ("normal", "+z (toward the camera)"),
        ("diffuse", "sRGB-encoded"),
        ("position", "view-space position"),
    ] {
        let legend = choose(aov);
        assert!(legend.contains(words), "{aov}: {legend}");
    }
    // The object ids: the legend's swatch is the colour of the object's pixels.
    choose("object_id");
    let image = decode_png(&browser.shown_png("left"));
    let swatch = browser.run(
        "return getComputedStyle(document.querySelector('#legend [data-object=\"0\"] .swatch')).backgroundColor;",
    );
    let [r, g, b, _] = image.at(256, 256);
    assert_eq!(swatch, format!("rgb({r}, {g}, {b})"));
    server.assert_no_validation_messages();
}
