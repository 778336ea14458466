//! The teaching pages in `docs/` stay true to the code: every quoted block is still in its file,
//! verbatim; every picture and relative link exists; every picture comes from `vkshade gallery`
//! (`src/gallery.rs`); the warnings a page shows are the ones vkshade prints. No device needed
//! (`tests/gallery.rs` renders the pictures).
//!
//! The quote scheme: a fenced block right after a line `<!-- quote PATH -->` (PATH relative to
//! the repository root) must equal a run of consecutive lines of PATH, character for character,
//! indentation included. Every ```glsl block of `docs/` must be such a quote.

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use common::repo_path;
use vkshade::figures::DRAWN;
use vkshade::gallery::{FIGURES, IMAGES_DIR};

/// The pages of the notes' topics: each quotes the code and shows pictures.
const TOPIC_PAGES: &[&str] = &[
    "docs/phong-model.md",
    "docs/lights.md",
    "docs/specular.md",
    "docs/parameters.md",
    "docs/triangle-normals.md",
    "docs/flat-vs-smooth.md",
    "docs/vertex-normals.md",
    "docs/gouraud-vs-phong.md",
    "docs/comparison.md",
    "docs/toon.md",
];

/// `README.md` and every `docs/*.md`, as (path relative to the root, text).
fn pages() -> Vec<(String, String)> {
    let mut names = vec!["README.md".to_string()];
    let mut docs: Vec<String> = std::fs::read_dir(repo_path("docs"))
        .expect("docs/")
        .map(|e| {
            e.expect("docs/ entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|n| n.ends_with(".md"))
        .map(|n| format!("docs/{n}"))
        .collect();
    docs.sort();
    names.extend(docs);
    names
        .into_iter()
        .map(|name| {
            let text = std::fs::read_to_string(repo_path(&name)).expect("read page");
            (name, text.replace('\r', ""))
        })
        .collect()
}

/// A fenced code block of a page.
struct Block {
    /// 1-based line of the opening fence.
    line: usize,
    /// The info string (`glsl`, `rust`, …).
    info: String,
    /// What the block quotes, from the `<!-- quote PATH -->` line just above it.
    quotes: Option<String>,
    body: Vec<String>,
}

/// The `<!-- quote PATH -->` on this line, if it is one.
fn quote_marker(line: &str) -> Option<&str> {
    line.trim()
        .strip_prefix("<!-- quote ")?
        .strip_suffix("-->")
        .map(str::trim)
}

/// Every fenced block (``` or ~~~); a marker that no block follows is an error.
fn blocks(page: &str, text: &str) -> Result<Vec<Block>, String> {
    let lines: Vec<&str> = text.lines().collect();
    let mut blocks = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        if let Some(path) = quote_marker(line) {
            let next = lines.get(i + 1).map(|l| l.trim_start());
            if !next.is_some_and(|l| l.starts_with("```") || l.starts_with("~~~")) {
                return Err(format!(
                    "{page}:{}: `<!-- quote {path} -->` must be followed at once by a fenced block",
                    i + 1
                ));
            }
        }
        let trimmed = line.trim_start();
        let fence = if trimmed.starts_with("```") {
            "```"
        } else if trimmed.starts_with("~~~") {
            "~~~"
        } else {
            i += 1;
            continue;
        };
        let indent = line.len() - trimmed.len();
        let quotes = i
            .checked_sub(1)
            .and_then(|p| quote_marker(lines[p]))
            .map(str::to_string);
        let info = trimmed[fence.len()..].trim().to_string();
        let start = i;
        let mut body = Vec::new();
        i += 1;
        loop {
            let Some(line) = lines.get(i) else {
                return Err(format!(
                    "{page}:{}: the fenced block is never closed",
                    start + 1
                ));
            };
            if line.trim() == fence {
                break;
            }
            // Inside an indented fence (a list item), the indentation of the fence is not content.
            let strip = line.len() - line.trim_start().len();
            body.push(line[strip.min(indent)..].to_string());
            i += 1;
        }
        blocks.push(Block {
            line: start + 1,
            info,
            quotes,
            body,
        });
        i += 1;
    }
    Ok(blocks)
}

/// Why `body` is not a run of consecutive lines of `file`, or `None` when it is.
fn quote_drift(body: &[String], file: &[&str]) -> Option<String> {
    if body.is_empty() {
        return Some("the block is empty".to_string());
    }
    if file.len() >= body.len()
        && (0..=file.len() - body.len()).any(|s| body.iter().zip(&file[s..]).all(|(b, f)| b == f))
    {
        return None;
    }
    // Name the first line where the best-matching run breaks off.
    let mut best = (0, 0); // (lines matched, block line that broke)
    for start in 0..file.len() {
        let matched = body
            .iter()
            .zip(&file[start..])
            .take_while(|(b, f)| b == f)
            .count();
        if matched > best.0 {
            best = (matched, matched);
        }
    }
    let (matched, at) = best;
    Some(if matched == 0 {
        format!("its first line is not in the file: {:?}", body[0])
    } else {
        format!(
            "its first {matched} line(s) are in the file, but then line {} of the block, {:?}, is not what follows there",
            at + 1,
            body[at]
        )
    })
}

#[test]
fn every_quote_is_verbatim_in_its_file() {
    let mut problems = Vec::new();
    let mut quotes = 0;
    for (page, text) in pages() {
        let blocks = match blocks(&page, &text) {
            Ok(blocks) => blocks,
            Err(e) => {
                problems.push(e);
                continue;
            }
        };
        for (index, block) in blocks.iter().enumerate() {
            let name = format!("{page}: block {} (line {})", index + 1, block.line);
            let Some(path) = &block.quotes else {
                if page.starts_with("docs/") && block.info == "glsl" {
                    problems.push(format!(
                        "{name}: a GLSL block must be a quote (`<!-- quote shaders/FILE -->` above it)"
                    ));
                }
                continue;
            };
            quotes += 1;
            let Ok(source) = std::fs::read_to_string(repo_path(path)) else {
                problems.push(format!("{name}: quotes {path}, which does not exist"));
                continue;
            };
            let source = source.replace('\r', "");
            let file: Vec<&str> = source.lines().collect();
            if let Some(why) = quote_drift(&block.body, &file) {
                problems.push(format!(
                    "{name}: the quote of {path} drifted from the file: {why}"
                ));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    assert!(quotes >= TOPIC_PAGES.len(), "only {quotes} quotes found");
}

#[test]
fn the_quote_check_catches_drift() {
    let file = ["a", "    b", "c", "d"];
    let body = |lines: &[&str]| lines.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert_eq!(quote_drift(&body(&["    b", "c"]), &file), None);
    assert!(
        quote_drift(&body(&["b", "c"]), &file).is_some(),
        "indentation"
    );
    assert!(
        quote_drift(&body(&["a", "c"]), &file).is_some(),
        "not contiguous"
    );
    assert!(
        quote_drift(&body(&["c", "d", "e"]), &file).is_some(),
        "past the end"
    );
    assert!(quote_drift(&body(&[]), &file).is_some(), "empty");
    let text = "<!-- quote x -->\n```glsl\n    b\n```\n";
    let parsed = blocks("p", text).unwrap();
    assert_eq!(parsed.len(), 1);
    assert_eq!(parsed[0].quotes.as_deref(), Some("x"));
    assert_eq!(parsed[0].body, ["    b"]);
    assert!(blocks("p", "<!-- quote x -->\n\n```\nb\n```\n").is_err());
    assert!(blocks("p", "```\nb\n").is_err());
}

/// Every link target of a Markdown page: `[..](target)`, `![..](target)`, `<img src="target">`.
fn link_targets(text: &str) -> Vec<String> {
    let mut targets = Vec::new();
    let mut in_fence = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") || line.trim_start().starts_with("~~~") {
            in_fence = !in_fence;
        }
        if in_fence {
            continue;
        }
        let mut rest = line;
        while let Some(at) = rest.find("](") {
            let after = &rest[at + 2..];
            let Some(end) = after.find(')') else { break };
            targets.push(after[..end].trim().to_string());
            rest = &after[end..];
        }
        let mut rest = line;
        while let Some(at) = rest.find("src=\"") {
            let after = &rest[at + 5..];
            let Some(end) = after.find('"') else { break };
            targets.push(after[..end].to_string());
            rest = &after[end..];
        }
    }
    targets
}

/// A link target as a path relative to the root, or `None` for URLs and in-page anchors.
fn local_target(page: &str, target: &str) -> Option<PathBuf> {
    if target.contains("://") || target.starts_with('#') || target.starts_with("mailto:") {
        return None;
    }
    let target = target.split('#').next().unwrap_or(target);
    let dir = Path::new(page).parent().unwrap_or(Path::new(""));
    Some(dir.join(target))
}

#[test]
fn every_picture_and_link_exists() {
    let mut missing = Vec::new();
    for (page, text) in pages() {
        for target in link_targets(&text) {
            let Some(path) = local_target(&page, &target) else {
                continue;
            };
            if !repo_path(&path.to_string_lossy()).exists() {
                missing.push(format!("{page}: links {target}, which does not exist"));
            }
        }
    }
    assert!(missing.is_empty(), "{}", missing.join("\n"));
}

/// The file names under `docs/images/` that the pages show.
fn shown_pictures() -> BTreeSet<String> {
    let mut shown = BTreeSet::new();
    for (page, text) in pages() {
        for target in link_targets(&text) {
            let Some(path) = local_target(&page, &target) else {
                continue;
            };
            let path = path.to_string_lossy().replace("docs/../", "");
            if let Some(name) = Path::new(&path)
                .strip_prefix(IMAGES_DIR)
                .ok()
                .and_then(|p| p.to_str())
            {
                shown.insert(name.to_string());
            }
        }
    }
    shown
}

#[test]
fn every_picture_comes_from_the_gallery_and_is_shown() {
    // Rendered from scenes, and drawn (diagrams, charts, differences): both by `vkshade gallery`.
    let made: BTreeSet<String> = FIGURES
        .iter()
        .map(|f| f.image)
        .chain(DRAWN.iter().map(|d| d.image))
        .map(str::to_string)
        .collect();
    let committed: BTreeSet<String> = std::fs::read_dir(repo_path(IMAGES_DIR))
        .expect("docs/images")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    let stray: Vec<_> = committed.difference(&made).collect();
    assert!(
        stray.is_empty(),
        "in {IMAGES_DIR} but not made by `vkshade gallery` (src/gallery.rs): {stray:?}"
    );
    let uncommitted: Vec<_> = made.difference(&committed).collect();
    assert!(
        uncommitted.is_empty(),
        "made by the gallery but not committed (run `vkshade gallery -o {IMAGES_DIR}`): {uncommitted:?}"
    );
    let shown = shown_pictures();
    let unshown: Vec<_> = made.difference(&shown).collect();
    assert!(unshown.is_empty(), "no page shows {unshown:?}");
}

#[test]
fn each_topic_page_quotes_code_and_shows_pictures_and_is_indexed() {
    let pages = pages();
    let index = &pages
        .iter()
        .find(|(name, _)| name == "docs/README.md")
        .expect("docs/README.md")
        .1;
    for topic in TOPIC_PAGES {
        let (_, text) = pages
            .iter()
            .find(|(name, _)| name == topic)
            .unwrap_or_else(|| panic!("{topic} is missing"));
        let file = Path::new(topic).file_name().unwrap().to_string_lossy();
        assert!(
            index.contains(&format!("]({file})")),
            "docs/README.md does not link {file}"
        );
        assert!(text.contains("<!-- quote "), "{topic} quotes no code");
        assert!(text.contains("](images/"), "{topic} shows no picture");
    }
    let readme = &pages[0].1;
    assert!(
        readme.contains("](docs/README.md)"),
        "README.md does not link the docs index"
    );
}

#[test]
fn the_warnings_a_page_shows_are_the_ones_vkshade_prints() {
    // docs/parameters.md: `vkshade render scenes/sphere.toml` (the README's first command) prints
    // no warning, and what `vkshade check scenes/gallery/shininess.toml` prints.
    let page = std::fs::read_to_string(repo_path("docs/parameters.md")).expect("parameters.md");
    let example = vkshade::scene::Scene::load("scenes/sphere.toml").expect("the example scene");
    assert_eq!(example.warnings, Vec::<String>::new(), "the example scene");
    let strip =
        vkshade::scene::Scene::load("scenes/gallery/shininess.toml").expect("the strip's scene");
    assert!(!strip.warnings.is_empty());
    for warning in &strip.warnings {
        let line = format!("vkshade: warning: {warning}");
        assert!(
            page.contains(&line),
            "docs/parameters.md should show, verbatim:\n{line}"
        );
    }
}

/// Every scene of `scenes/` (the examples, the gallery's, the grading scenes) keeps the notes'
/// parameter tips, or says why it breaks one on purpose (`breaks_tips`), and then its warnings say
/// so too.
#[test]
fn the_course_scenes_keep_the_tips_or_say_why() {
    fn scenes(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).expect("a scene folder") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                scenes(&path, out);
            } else if path.extension().is_some_and(|e| e == "toml") {
                out.push(path);
            }
        }
    }
    let mut found = Vec::new();
    scenes(&repo_path("scenes"), &mut found);
    assert!(found.len() > 30, "{found:?}");
    let mut unexplained = Vec::new();
    for path in found {
        let scene = vkshade::scene::Scene::load(&path).expect("a course scene loads");
        for warning in scene.warnings {
            if !warning.contains("; on purpose: ") {
                unexplained.push(warning);
            }
        }
    }
    assert!(unexplained.is_empty(), "{}", unexplained.join("\n"));
}

/// A student starting from `docs/README.md` reaches, by following links from page to page,
/// every page of `docs/`, every picture of `docs/images/` and every exercise file.
#[test]
fn from_the_docs_index_every_page_picture_and_exercise_is_reachable() {
    let pages: std::collections::BTreeMap<String, String> = pages().into_iter().collect();
    let mut reached = BTreeSet::from(["docs/README.md".to_string()]);
    let mut queue = vec!["docs/README.md".to_string()];
    while let Some(current) = queue.pop() {
        let Some(text) = pages.get(&current) else {
            continue; // a picture or another file: reached, not followed
        };
        for target in link_targets(text) {
            let Some(path) = local_target(&current, &target) else {
                continue;
            };
            // Normalize `docs/../README.md` to `README.md`.
            let mut parts: Vec<String> = Vec::new();
            for part in path.to_string_lossy().split('/') {
                match part {
                    ".." => {
                        parts.pop();
                    }
                    "." | "" => {}
                    other => parts.push(other.to_string()),
                }
            }
            let name = parts.join("/");
            if reached.insert(name.clone()) {
                queue.push(name);
            }
        }
    }
    // The index lists every page itself.
    let index = &pages["docs/README.md"];
    let unlisted: Vec<&String> = pages
        .keys()
        .filter(|p| p.starts_with("docs/") && *p != "docs/README.md")
        .filter(|p| !index.contains(&format!("]({})", &p["docs/".len()..])))
        .collect();
    assert!(
        unlisted.is_empty(),
        "docs/README.md does not list {unlisted:?}"
    );
    let mut unreachable: Vec<String> = pages
        .keys()
        .filter(|p| p.starts_with("docs/") && !reached.contains(*p))
        .cloned()
        .collect();
    for figure in FIGURES
        .iter()
        .map(|f| f.image)
        .chain(DRAWN.iter().map(|d| d.image))
    {
        let name = format!("{IMAGES_DIR}/{figure}");
        if !reached.contains(&name) {
            unreachable.push(name);
        }
    }
    for exercise in [
        "docs/exercises.md",
        "docs/student-template.frag",
        "docs/student-template.vert",
        "docs/shader-interface.md",
        "docs/study-lavapipe.md",
    ] {
        if !reached.contains(exercise) {
            unreachable.push(exercise.to_string());
        }
    }
    assert!(
        unreachable.is_empty(),
        "not reachable from docs/README.md by links: {unreachable:?}"
    );
}

/// The notes' many-lights sum covers both terms: wherever a page sums over the lights, the
/// bracket after the sum says so.
#[test]
fn every_sum_over_the_lights_is_bracketed() {
    for (page, text) in pages() {
        for (at, _) in text.match_indices("\\sum_l") {
            let after = text[at + "\\sum_l".len()..].trim_start();
            let bracketed =
                after.starts_with("\\left(") || after.starts_with('(') || after.starts_with("f_{l");
            assert!(
                bracketed,
                "{page}: a sum over the lights without brackets: {}",
                &text[at..(at + 60).min(text.len())]
            );
        }
    }
}

/// The spot's soft edge is a linear ramp in cos θ; nothing calls it a smooth step (GLSL's
/// smoothstep is another curve, which fails the spot grading scene).
#[test]
fn the_soft_edge_is_not_called_a_smooth_step() {
    let mut texts: Vec<(String, String)> = pages();
    for entry in std::fs::read_dir(repo_path("shaders")).expect("shaders/") {
        let path = entry.expect("entry").path();
        let text = std::fs::read_to_string(&path).expect("read a shader");
        texts.push((path.display().to_string(), text));
    }
    for (name, text) in texts {
        let lower = text.to_lowercase();
        for phrase in ["smooth step", "smooth falloff", "smooth fall-off"] {
            assert!(!lower.contains(phrase), "{name} says {phrase:?}");
        }
    }
}

/// The topic pages as `docs/README.md`'s table numbers them: (number, file name).
fn numbered_topics(index: &str) -> Vec<(usize, String)> {
    index
        .lines()
        .filter_map(|line| {
            let mut cells = line.split('|').map(str::trim).skip(1);
            let number = cells.next()?.parse::<usize>().ok()?;
            let link = cells.next()?;
            let file = link.split("](").nth(1)?.split(')').next()?;
            Some((number, file.to_string()))
        })
        .collect()
}

/// Every "[page N](file)" of the index names the number the table gives that file, and the
/// "Next:" line of each topic page leads to the next one in the table (the last to the exercises).
#[test]
fn the_page_numbers_and_the_next_links_follow_the_index() {
    let index = std::fs::read_to_string(repo_path("docs/README.md")).expect("docs/README.md");
    let topics = numbered_topics(&index);
    let files: Vec<&str> = topics.iter().map(|(_, f)| f.as_str()).collect();
    let expected: Vec<&str> = TOPIC_PAGES
        .iter()
        .map(|p| p.trim_start_matches("docs/"))
        .collect();
    assert_eq!(files, expected, "the index's table, in order");
    assert!(topics.iter().enumerate().all(|(i, (n, _))| *n == i + 1));
    let mut wrong = Vec::new();
    for (at, _) in index.match_indices("[page ") {
        let rest = &index[at + "[page ".len()..];
        let number: usize = rest
            .split(']')
            .next()
            .and_then(|n| n.parse().ok())
            .expect("a page number");
        let file = rest.split("](").nth(1).and_then(|r| r.split(')').next());
        let listed = topics.iter().find(|(_, f)| Some(f.as_str()) == file);
        if listed.map(|(n, _)| *n) != Some(number) {
            wrong.push(format!(
                "docs/README.md says page {number} for {file:?}, the table says {:?}",
                listed.map(|(n, _)| n)
            ));
        }
    }
    for (i, file) in files.iter().enumerate() {
        let text = std::fs::read_to_string(repo_path(&format!("docs/{file}"))).expect("page");
        let next: Vec<&str> = text
            .lines()
            .filter(|l| l.starts_with("Next: "))
            .filter_map(|l| l.split("](").nth(1)?.split(')').next())
            .collect();
        let want = files.get(i + 1).copied().unwrap_or("exercises.md");
        if next != [want] {
            wrong.push(format!(
                "docs/{file}: its Next: line leads to {next:?}, the index's order to {want}"
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// `docs/exercises.md` names the colours `vkshade grade`'s pictures have: the magma difference
/// panel (pale yellow at the full scale), the cyan frames, the green NaN pixels and the two
/// colours of the signed image.
#[test]
fn the_exercises_page_names_the_colours_grade_draws() {
    use vkshade::grade::{HEATMAP_SCALE, signed_difference};
    use vkshade::image::FloatImage;
    use vkshade::image::compare::{BLOB_COLOUR, NON_FINITE_COLOUR, difference_map};
    let text = std::fs::read_to_string(repo_path("docs/exercises.md")).expect("exercises.md");
    let text = text.split_whitespace().collect::<Vec<_>>().join(" ");
    let says = |phrase: &str| {
        assert!(
            text.contains(phrase),
            "docs/exercises.md should say {phrase:?}"
        )
    };
    // One pixel each: equal, yours brighter by the full scale, yours darker, yours NaN.
    let grey = |v: f32| [v, v, v, 1.0];
    let expected = FloatImage {
        width: 4,
        height: 1,
        pixels: vec![grey(0.5); 4],
    };
    let full = HEATMAP_SCALE as f32;
    let actual = FloatImage {
        width: 4,
        height: 1,
        pixels: vec![
            grey(0.5),
            grey(0.5 + full),
            grey(0.5 - full),
            grey(f32::NAN),
        ],
    };
    let map = difference_map(&expected, &actual, HEATMAP_SCALE).expect("same size");
    assert_eq!(map.pixels[0], [0, 0, 0, 255], "black = equal");
    let yellow = map.pixels[1];
    assert!(yellow[0] > 240 && yellow[1] > 240 && yellow[2] > 150 && yellow[2] < 220);
    says("black where the two are equal");
    says(&format!("pale yellow = {HEATMAP_SCALE} off"));
    says("**magma**");
    assert!(!text.contains("white = "), "the heatmap has no white");
    assert_eq!(map.pixels[3], NON_FINITE_COLOUR);
    assert_eq!(NON_FINITE_COLOUR, [0, 255, 0, 255]);
    says("**Green pixels** in the difference panel are NaN or infinite");
    assert_eq!(BLOB_COLOUR, [0, 255, 255, 255]);
    says("**Cyan frames**");
    let signed = signed_difference(&expected, &actual, HEATMAP_SCALE);
    let orange = |p: [u8; 4]| p[0] > p[1] && p[1] > p[2];
    let blue = |p: [u8; 4]| p[2] > p[1] && p[1] > p[0];
    assert_eq!(signed.pixels[0], [0, 0, 0, 255]);
    assert!(orange(signed.pixels[1]), "{:?}", signed.pixels[1]);
    assert!(blue(signed.pixels[2]), "{:?}", signed.pixels[2]);
    assert!(orange(signed.pixels[3]), "{:?}", signed.pixels[3]);
    says(
        "blue where the reference is brighter (yours is too dark), orange where yours is brighter, black where they agree",
    );
    says(&format!(
        "full strength at {HEATMAP_SCALE} off. A NaN pixel is full orange there"
    ));
}

/// The port the pages' explorer links assume (`vkshade explore --port 8080`).
const EXPLORER_PORT: u16 = 8080;

/// Every topic page and the exercises open their live experiment: the command
/// `vkshade explore scenes/…` with a scene of the page's own figures (a grading scene for the
/// exercises), and the link that loads the same scene into a running explorer
/// (`/?scene=NAME`, NAME relative to `scenes/`).
#[test]
fn every_page_opens_its_scene_in_the_explorer() {
    let mut pages: Vec<&str> = TOPIC_PAGES.to_vec();
    pages.push("docs/exercises.md");
    let mut wrong = Vec::new();
    for page in pages {
        let text = std::fs::read_to_string(repo_path(page)).expect("page");
        let flat = text.split_whitespace().collect::<Vec<_>>().join(" ");
        let Some(at) = flat.find("**Open this in the explorer**") else {
            wrong.push(format!("{page}: no \"**Open this in the explorer**\""));
            continue;
        };
        let rest = &flat[at..];
        let scene = rest
            .split("`vkshade explore ")
            .nth(1)
            .and_then(|r| r.split('`').next())
            .unwrap_or("");
        let url = rest
            .split("](")
            .nth(1)
            .and_then(|r| r.split(')').next())
            .unwrap_or("");
        let Some(name) = scene.strip_prefix("scenes/") else {
            wrong.push(format!(
                "{page}: the command names {scene:?}, not a scene of scenes/"
            ));
            continue;
        };
        if let Err(e) = vkshade::scene::Scene::load(repo_path(scene)) {
            wrong.push(format!("{page}: {scene} does not load: {e}"));
        }
        let want = format!("http://127.0.0.1:{EXPLORER_PORT}/?scene={name}");
        if url != want {
            wrong.push(format!(
                "{page}: the link is {url:?}, for {scene} it is {want}"
            ));
        }
        if !rest.contains(&format!("`vkshade explore --port {EXPLORER_PORT}`")) {
            wrong.push(format!("{page}: the link's explorer command is not named"));
        }
        // The scene of one of the page's own rendered figures; a page that shows only drawn ones
        // (diagrams, charts) opens a gallery scene; the exercises, a grading scene.
        let shows = |image: &str| {
            text.contains(&format!("](images/{image})"))
                || text.contains(&format!("src=\"images/{image}\""))
        };
        let renders_none = !FIGURES.iter().any(|f| shows(f.image));
        let own = FIGURES
            .iter()
            .any(|f| f.scene == scene && (shows(f.image) || renders_none))
            || (page == "docs/exercises.md" && name.starts_with("grade/"));
        if !own {
            wrong.push(format!(
                "{page}: {scene} is not the scene of a figure the page shows"
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The cost page's sentences, from the committed study report and the example scene: each
/// image size's frame times of Gouraud and Phong at the same tessellation, and the counts that
/// explain them (vertices lit by Gouraud, pixels lit by Phong).
fn cost_sentences() -> Vec<String> {
    use vkshade::shading::ShadingMethod;
    let text = std::fs::read_to_string(repo_path("docs/study-lavapipe.md")).expect("the report");
    let study = vkshade::study::from_markdown(&text).expect("the report reads back");
    let wall = |method: ShadingMethod, segments: u32, size: u32| {
        study
            .rows
            .iter()
            .find(|r| r.method == method && r.segments == segments && r.size == size)
            .map(|r| r.wall_ms)
            .unwrap_or_else(|| panic!("no row {method:?} S = {segments} at {size}"))
    };
    let mut out = Vec::new();
    for size in [256, 512, 1024] {
        let cells: Vec<String> = [8, 64, 256, 512]
            .iter()
            .map(|&s| {
                let (g, p) = (
                    wall(ShadingMethod::Gouraud, s, size),
                    wall(ShadingMethod::Phong, s, size),
                );
                format!("{g:.2} / {p:.2} ({:.2})", g / p)
            })
            .collect();
        out.push(format!("| {size} × {size} | {} |", cells.join(" | ")));
    }
    // The example sphere (radius 1, centred on the view axis) on screen: the tangent cone from
    // the eye has half-angle asin(r / d), so its disc's radius is tan of that over tan(fov / 2)
    // of half the image.
    let scene = vkshade::scene::Scene::load(repo_path("scenes/sphere.toml")).expect("scene");
    let d = (scene.camera.eye - scene.camera.target).length();
    let half = (1.0 / d).asin().tan() / (scene.camera.fov_y_deg.to_radians() / 2.0).tan();
    let pixels = |size: f64| std::f64::consts::PI * (half * size / 2.0).powi(2);
    let vertices = |s: u32| (s / 2 + 1) * (s + 1);
    out.push(format!(
        "sphere covers about {:.0} k pixels at 256 × 256 and {:.0} k at 1024 × 1024",
        pixels(256.0) / 1e3,
        pixels(1024.0) / 1e3
    ));
    out.push(format!(
        "S = 64 has {} vertices, S = 256 {} and S = 512 {}",
        vertices(64),
        vertices(256),
        vertices(512)
    ));
    out
}

#[test]
fn the_cost_page_shows_the_measured_costs() {
    let page = std::fs::read_to_string(repo_path("docs/comparison.md")).expect("comparison.md");
    let flat = page.split_whitespace().collect::<Vec<_>>().join(" ");
    let mut missing = Vec::new();
    for sentence in cost_sentences() {
        println!("{sentence}");
        if !flat.contains(&sentence.split_whitespace().collect::<Vec<_>>().join(" ")) {
            missing.push(sentence);
        }
    }
    for chart in [
        "](images/accuracy_vs_time.png)",
        "](images/accuracy_vs_time_256.png)",
    ] {
        if !page.contains(chart) {
            missing.push(format!("the chart {chart}"));
        }
    }
    assert!(
        missing.is_empty(),
        "docs/comparison.md should show, verbatim:\n{}",
        missing.join("\n")
    );
}

/// The scan-line section says which interpolation vkshade's varyings have: perspective-correct
/// (GLSL's default), `flat` for flat shading, none `noperspective`. True of the shaders.
#[test]
fn the_scan_line_section_names_the_interpolation_the_shaders_use() {
    let page = std::fs::read_to_string(repo_path("docs/gouraud-vs-phong.md")).expect("page");
    let page = page.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(page.contains("## Scan lines and barycentric coordinates"));
    assert!(page.contains(
        "*For a triangle, and interpolation that is affine in screen space, the two agree*"
    ));
    assert!(
        page.contains(
            "flat shading's are `flat`, not interpolated at all; none is `noperspective`"
        )
    );
    let mut flat_outputs = 0;
    for entry in std::fs::read_dir(repo_path("shaders")).expect("shaders/") {
        let path = entry.expect("entry").path();
        let text = std::fs::read_to_string(&path).expect("a shader");
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            !text.contains("noperspective"),
            "{name} has a noperspective varying"
        );
        for line in text.lines().filter(|l| l.contains(" flat out ")) {
            assert!(
                name.starts_with("flat"),
                "{name}: a flat varying outside flat shading: {line}"
            );
            flat_outputs += 1;
        }
    }
    assert!(flat_outputs > 0, "flat shading's varyings are `flat`");
}
