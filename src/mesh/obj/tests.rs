//! The OBJ and MTL loader's tests.

use std::collections::HashSet;

use super::parse::word_count;
use super::*;
use proptest::prelude::*;

fn data(rel: &str) -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data")).join(rel)
}

fn load(rel: &str) -> ObjModel {
    match load_obj(&data(rel)) {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    }
}

fn parse(text: &str) -> Result<ObjModel, MeshError> {
    parse_obj_bytes(text.as_bytes(), Path::new("test.obj"), None)
}

fn part<'a>(m: &'a ObjModel, name: &str) -> &'a ObjPart {
    match m.parts.iter().find(|p| p.name == name) {
        Some(p) => p,
        None => panic!("no part {name}"),
    }
}

fn material<'a>(m: &'a ObjModel, name: &str) -> &'a ObjMaterial {
    let found = m
        .parts
        .iter()
        .filter_map(|p| p.material.as_ref())
        .find(|mat| mat.name == name);
    match found {
        Some(mat) => mat,
        None => panic!("no material {name}"),
    }
}

/// Every part is well formed, and its smooth normals are unit length in every mode.
fn check_parts(m: &ObjModel) {
    for p in &m.parts {
        assert!(p.triangle_count() > 0);
        assert!(p.indices.iter().all(|&i| (i as usize) < p.positions.len()));
        if let Some(n) = &p.file_normals {
            assert_eq!(n.len(), p.positions.len());
        }
        for mode in [NormalMode::Average, NormalMode::Area, NormalMode::Angle] {
            let options = NormalOptions {
                mode,
                ..Default::default()
            };
            let mesh = p.to_mesh(&options, true);
            assert_eq!(mesh.validate(), Ok(()));
            for n in &mesh.normals {
                let len = n.iter().map(|c| c * c).sum::<f32>().sqrt();
                assert!((len - 1.0).abs() < 1e-5, "{}: {n:?}", p.name);
            }
        }
    }
}

use crate::mesh::NormalMode;

#[test]
fn triangle_counts_match_the_shared_table() {
    for (file, tris) in [
        ("cube_tinyobj/cube.obj", 12),
        ("cornell_tobj/cornell_box.obj", 36),
        ("cornell_mcguire/CornellBox-Original.obj", 36),
        ("spot/spot_triangulated.obj", 5856),
        ("hard/regr01.obj", 2710),
        ("hard/concave_polygon.obj", 64),
        ("hard/issue-319-002.obj", 14),
        ("hard/catmark_torus_creases0.obj", 64),
    ] {
        let m = load(file);
        assert_eq!(m.triangle_count(), tris, "{file}");
        check_parts(&m);
    }
}

#[test]
fn cube_groups_and_materials() {
    let m = load("cube_tinyobj/cube.obj");
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    let names: Vec<&str> = m.parts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "front cube",
            "back  cube",
            "right cube",
            "top cube",
            "left cube",
            "bottom cube"
        ]
    );
    // `g back  cube` has no usemtl: it keeps white.
    let back = part(&m, "back  cube")
        .material
        .as_ref()
        .map(|m| m.name.as_str());
    assert_eq!(back, Some("white"));
    let red = material(&m, "red");
    assert_eq!(
        (red.ka, red.kd, red.ks),
        ([0.0; 3], [1.0, 0.0, 0.0], [0.0; 3])
    );
    assert_eq!((red.shininess, red.emission, red.illum), (None, None, None));
    // Quad f 4 3 7 8 → (4, 3, 7), (4, 7, 8): 4 vertices, 2 triangles.
    let right = part(&m, "right cube");
    assert_eq!(right.positions.len(), 4);
    assert_eq!(right.indices, vec![0, 1, 2, 0, 2, 3]);
    assert_eq!(right.positions[0], [2.0, 2.0, 2.0]);
    assert_eq!(right.file_normals, None);
}

#[test]
fn cornell_light_has_its_ke() {
    let m = load("cornell_mcguire/CornellBox-Original.obj");
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    let light = material(&m, "light");
    assert_eq!(light.emission, Some([17.0, 12.0, 4.0]));
    assert_eq!(light.ka, [0.78; 3]);
    assert_eq!(light.kd, [0.78; 3]);
    assert_eq!(light.ks, [0.0; 3]);
    assert_eq!(light.shininess, Some(10.0));
    assert_eq!(light.illum, Some(2));
    assert_eq!(material(&m, "floor").emission, Some([0.0; 3]));
    let used: HashSet<&str> = m
        .parts
        .iter()
        .filter_map(|p| p.material.as_ref().map(|m| m.name.as_str()))
        .collect();
    assert_eq!(used.len(), 8);
}

#[test]
fn tobj_cornell_box_reads_both_mtllibs() {
    let m = load("cornell_tobj/cornell_box.obj");
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    assert_eq!(
        material(&m, "white").emission,
        Some([1.0; 3]),
        "inline comment"
    );
    assert_eq!(material(&m, "light").ka, [20.0; 3]);
    // Blue is only on the front wall, whose face is commented out.
    assert!(m.parts.iter().all(|p| p.name != "front_wall"));
    let mut w = Vec::new();
    let mtl2 = load_mtl(&data("cornell_tobj/cornell_box2.mtl"), &mut w)
        .ok()
        .flatten();
    let blue = mtl2.and_then(|mats| mats.into_iter().find(|m| m.name == "blue"));
    assert_eq!(blue.and_then(|b| b.shininess), Some(10.0));
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(material(&m, "red").illum, Some(2));
    assert_eq!(material(&m, "green").kd, [0.0, 1.0, 0.0]);
    assert_eq!(part(&m, "light").triangle_count(), 2);
}

#[test]
fn latin1_file_loads_with_a_warning() {
    let m = load("hard/regr01.obj");
    let utf8: Vec<&String> = m
        .warnings
        .iter()
        .filter(|w| w.contains("not valid UTF-8"))
        .collect();
    assert_eq!(utf8.len(), 2, "OBJ and MTL: {:?}", m.warnings);
    assert!(utf8[0].starts_with(&data("hard/regr01.obj").display().to_string()));
    assert!(
        !m.warnings.iter().any(|w| w.contains("not defined")),
        "{:?}",
        m.warnings
    );
    // Terraindæk, with æ (0xE6 in ISO-8859-1) replaced the same way in OBJ and MTL.
    let terrain = material(&m, "Terraind\u{FFFD}k");
    assert_eq!(terrain.kd, [0.4, 0.3, 0.3]);
    assert_eq!(terrain.shininess, Some(0.0));
}

#[test]
fn concave_polygon_keeps_its_single_normal() {
    let m = load("hard/concave_polygon.obj");
    assert_eq!(m.parts.len(), 1);
    let p = &m.parts[0];
    let normals = p.file_normals.as_deref();
    assert!(normals.is_some_and(|n| n.iter().all(|&v| v == [1.0, 0.0, -0.0])));
    let mat = material(&m, "test");
    assert_eq!(mat.shininess, Some(400.0));
    assert_eq!(mat.kd, [0.141176, 0.184314, 0.411765]);
    let mesh = p.to_mesh(&NormalOptions::default(), true);
    assert!(mesh.normals.iter().all(|&n| n == [1.0, 0.0, 0.0]));
}

#[test]
fn dangling_normal_indices_are_ignored_with_a_warning() {
    let m = load("hard/catmark_torus_creases0.obj");
    assert!(m.warnings.iter().any(|w| w.contains("no vt or vn")));
    assert!(m.parts.iter().all(|p| p.file_normals.is_none()));
}

#[test]
fn spot_is_closed_and_issue_319_is_not() {
    let spot = load("spot/spot_triangulated.obj");
    assert_eq!(spot.parts.len(), 1);
    let mesh = spot.parts[0].to_mesh(&NormalOptions::default(), true);
    assert!(mesh.is_closed());
    let ngons = load("hard/issue-319-002.obj");
    assert!(ngons.warnings.is_empty(), "{:?}", ngons.warnings);
    assert!(
        !ngons.parts[0]
            .to_mesh(&NormalOptions::default(), false)
            .is_closed()
    );
}

#[test]
fn errors_name_the_file_and_line() {
    let e = load_obj(&data("hard")).map(|_| ()).unwrap_err();
    assert!(matches!(e, MeshError::Directory { .. }));
    assert!(
        e.to_string()
            .ends_with("hard: is a directory, not an OBJ file"),
        "{e}"
    );
    let e = load_obj(&data("nope.obj")).map(|_| ()).unwrap_err();
    assert!(matches!(e, MeshError::Read { .. }), "{e}");
    assert!(
        e.to_string()
            .starts_with(&data("nope.obj").display().to_string())
    );
    assert!(!e.to_string().contains('\n'));

    let v3 = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let cases = [
        ("", "test.obj: has no faces"),
        ("v 1 2 3\n# no faces\n", "test.obj: has no faces"),
        ("f 1 2 3\n", "test.obj:1: vertex index 1 out of range"),
        (
            &format!("{v3}f 1 2 4\n"),
            "test.obj:4: vertex index 4 out of range",
        ),
        (
            &format!("{v3}f 0 1 2\n"),
            "test.obj:4: vertex index 0 out of range",
        ),
        (
            &format!("{v3}f -1 -2 -4\n"),
            "test.obj:4: vertex index -4 out of range",
        ),
        (
            &format!("{v3}vn 0 0 1\nf 1//1 2//2 3//1\n"),
            "test.obj:5: normal index 2",
        ),
        (&format!("{v3}f 1 2 x\n"), "test.obj:4: bad index \"x\""),
        (
            &format!("{v3}f 1/2/3/4 2 3\n"),
            "test.obj:4: bad face vertex",
        ),
        (
            &format!("{v3}f //1 2 3\n"),
            "test.obj:4: face vertex \"//1\" has no position",
        ),
        ("v 1 2\n", "test.obj:1: a vertex position needs 3 numbers"),
        ("v 1 2 3 0\n", "test.obj:1: vertex position is not finite"),
        ("v 1 2 1e39\n", "test.obj:1: vertex position is not finite"),
        ("v 1 2 3 4 5\n", "test.obj:1: a vertex has 3, 4"),
        ("vt x\n", "test.obj:1: bad texture coordinate"),
        ("vn 1 0\n", "test.obj:1: a normal needs 3 numbers"),
        (
            &format!("{v3}f 1 2 99999999999999999999999\n"),
            "test.obj:4: bad index",
        ),
        (
            &format!("{v3}vt 0 0\nf 1/-9223372036854775808 2/1 3/1\n"),
            "test.obj:5: texcoord index",
        ),
    ];
    for (text, want) in cases {
        match parse(text) {
            Ok(m) => panic!("{text:?} loaded: {m:?}"),
            Err(e) => assert!(e.to_string().starts_with(want), "{text:?}: {e}"),
        }
    }
}

#[test]
fn indices_relative_polygons_and_dropped_elements() {
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -0.5 1 0 2\n\
                f -5 -4 -3 -2 -1 # pentagon, relative, w = 2 on the last\n\
                f 1 2\nl 1 2 3\np 1\ns off\n";
    let m = match parse(text) {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    };
    let p = &m.parts[0];
    assert_eq!(p.name, "unnamed_object");
    // Fan (0, 1, 2), (0, 2, 3), (0, 3, 4).
    assert_eq!(p.indices, vec![0, 1, 2, 0, 2, 3, 0, 3, 4]);
    assert_eq!(p.positions[4], [-0.25, 0.5, 0.0]);
    assert_eq!(m.warnings.len(), 2, "{:?}", m.warnings);
    let mesh = p.to_mesh(&NormalOptions::default(), true);
    assert!(mesh.normals.iter().all(|&n| n == [0.0, 0.0, 1.0]));
}

#[test]
fn one_vertex_per_distinct_corner_and_parts_at_objects() {
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvn 0 0 1\n\
                f 1/1 2/1 3/1 4/1\n\
                f 1/2 2/1 3/1 # the same position, another texcoord: a vertex of its own\n\
                f 1/1/1 2/1 3/1 # a normal makes another corner too\n\
                o second\nf 3/1 2/1 1/1\n";
    let m = match parse(text) {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(m.parts.len(), 2);
    let p = &m.parts[0];
    assert_eq!(p.name, "unnamed_object");
    assert_eq!(p.indices, vec![0, 1, 2, 0, 2, 3, 4, 1, 2, 5, 1, 2]);
    assert_eq!(p.positions.len(), 6);
    assert_eq!((p.positions[4], p.positions[5]), ([0.0; 3], [0.0; 3]));
    // One corner of six has a normal: the part's file normals are dropped, with a warning.
    assert_eq!(p.file_normals, None);
    assert!(
        m.warnings.iter().any(|w| w.contains("only some corners")),
        "{:?}",
        m.warnings
    );
    // A new part numbers its vertices from 0, in order of first use.
    let q = &m.parts[1];
    assert_eq!(q.name, "second");
    assert_eq!(q.indices, vec![0, 1, 2]);
    assert_eq!(
        q.positions,
        vec![[1.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0; 3]]
    );
}

#[test]
fn objects_groups_and_missing_mtl() {
    let dir = match tempfile::tempdir() {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    let text = "mtllib missing.mtl\nmtllib real.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n\
                o first\nusemtl nowhere\nf 1 2 3\ng   second part  \nusemtl shiny\nf 3 2 1\n\
                usemtl dull\nf 1 3 2\n";
    let mtl = "newmtl shiny\nKd 0.5\nKs 1 1 1\nNs 64\nKe xyz 1 2 3\nd 0.5\n\
               newmtl dull\nKa 0.1 0.2 0.3\n";
    assert!(std::fs::write(dir.path().join("real.mtl"), mtl).is_ok());
    let m = match parse_obj_bytes(text.as_bytes(), Path::new("x.obj"), Some(dir.path())) {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    };
    let names: Vec<&str> = m.parts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["first", "second part", "second part"]);
    assert_eq!(m.parts[0].material, None);
    let shiny = m.parts[1].material.as_ref();
    assert_eq!(shiny.map(|s| s.kd), Some([0.5; 3]), "Kd r means r r r");
    assert_eq!(
        shiny.map(|s| (s.shininess, s.emission, s.illum)),
        Some((Some(64.0), None, None))
    );
    assert_eq!(
        m.parts[2].material.as_ref().map(|d| d.ka),
        Some([0.1, 0.2, 0.3])
    );
    let w = m.warnings.join("\n");
    assert!(w.contains("missing.mtl: MTL not found"), "{w}");
    assert!(w.contains("material \"nowhere\" is not defined"), "{w}");
    assert!(
        w.contains("real.mtl:5: Ke xyz: spectral and CIE XYZ colours are not read"),
        "{w}"
    );
    assert_eq!(m.warnings.len(), 3, "{w}");
}

#[test]
fn word_count_counts_as_split_whitespace_does() {
    for text in [
        "",
        " 1 2 3",
        "1\t2\x0b3\x0c4\r5",
        "1 2 # 3 4",
        "1 2 #3",
        "1/2/3 4//5 -1",
        "  \u{a0}1\u{2003}2 é 3 ",
        "1 2\u{85}3#x 4",
    ] {
        let want = text
            .split_whitespace()
            .take_while(|w| !w.starts_with('#'))
            .count();
        assert_eq!(word_count(text), want, "{text:?}");
    }
}

fn mtl(text: &str) -> Result<Vec<ObjMaterial>, MeshError> {
    parse_mtl(
        Cursor::new(text.as_bytes()),
        Path::new("a.mtl"),
        &mut Vec::new(),
    )
}

#[test]
fn mtl_values_are_checked_as_the_scene_format_checks_them() {
    let cases = [
        (
            "Kd nan 0 0",
            "a.mtl:2: Kd: NaN is not allowed here: numbers must be finite",
        ),
        ("Ka nan 1 1", "a.mtl:2: Ka: NaN is not allowed"),
        ("Ke inf 0 0", "a.mtl:2: Ke: inf is not allowed"),
        ("Kd 1e39 0 0", "a.mtl:2: Kd: 1e39 is beyond f32"),
        ("Kd 1e31", "a.mtl:2: Kd: 1e31 is too large"),
        ("Kd 1e-40 0 0", "a.mtl:2: Kd: 1e-40 is too small for f32"),
        ("Kd -1 0 0", "a.mtl:2: Kd: must not be negative (got -1)"),
        ("Ns -5", "a.mtl:2: Ns: must not be negative (got -5)"),
        ("Ns nan", "a.mtl:2: Ns: NaN is not allowed"),
        ("Ns 10 20", "a.mtl:2: Ns needs one number, not 2"),
        ("Ns", "a.mtl:2: Ns needs one number, not 0"),
        (
            "Kd 1 0 0 1",
            "a.mtl:2: Kd needs 3 numbers (r g b) or 1 (for all three), not 4",
        ),
        (
            "Kd 1 2",
            "a.mtl:2: Kd needs 3 numbers (r g b) or 1 (for all three), not 2",
        ),
        ("Ks", "a.mtl:2: Ks needs 3 numbers"),
        ("Kd 1 x 0", "a.mtl:2: Kd: \"x\" is not a number"),
        (
            "illum 300",
            "a.mtl:2: illum must be a whole number from 0 to 10 (got \"300\")",
        ),
        (
            "illum 11",
            "a.mtl:2: illum must be a whole number from 0 to 10",
        ),
        (
            "illum -1",
            "a.mtl:2: illum must be a whole number from 0 to 10",
        ),
    ];
    for (line, want) in cases {
        match mtl(&format!("newmtl m\n{line}\n")) {
            Ok(m) => panic!("{line:?} was accepted: {m:?}"),
            Err(e) => assert!(e.to_string().starts_with(want), "{line:?}: {e}"),
        }
    }
    // A statement before any newmtl is checked too.
    assert!(mtl("Kd nan 0 0\nnewmtl m\n").is_err());
    let ok =
        mtl("newmtl m\nKd 0.5\nKs 1 1 1 # white\nNs 0\nillum 10\nKe 0 0 0\nKd -0 1e30 1.2e-38\n");
    let m = match ok {
        Ok(mut list) => list.remove(0),
        Err(e) => panic!("{e}"),
    };
    assert_eq!(m.kd, [0.0, 1e30, 1.2e-38]);
    assert_eq!(
        (m.ks, m.shininess, m.illum),
        ([1.0; 3], Some(0.0), Some(10))
    );
    assert_eq!(m.emission, Some([0.0; 3]));
}

#[test]
fn an_mtl_named_a_thousand_times_is_read_once() {
    let dir = match tempfile::tempdir() {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    assert!(std::fs::write(dir.path().join("a.mtl"), "newmtl red\nKd 1 0 0\n").is_ok());
    let mut text = "mtllib a.mtl\nmtllib ./a.mtl\n".repeat(500);
    text.push_str("v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n");
    let reads = std::cell::Cell::new(0);
    let loader = |p: &Path, w: &mut Vec<String>| {
        reads.set(reads.get() + 1);
        load_mtl(&dir.path().join(p), w)
    };
    let (mut warnings, mut mtl_warnings) = (Vec::new(), Vec::new());
    let built = build_obj(
        &mut Cursor::new(text.as_bytes()),
        Path::new("x.obj"),
        Some(dir.path()),
        &mut warnings,
        &mut mtl_warnings,
        loader,
    );
    let built = match built {
        Ok(b) => b,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(reads.get(), 1);
    assert_eq!(built.materials.list.len(), 1);
    assert_eq!(built.parts[0].material_id, Some(0));
}

#[test]
fn a_later_mtl_takes_a_name_back_when_named_again() {
    let dir = match tempfile::tempdir() {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    let write = |name: &str, kd: &str| {
        assert!(std::fs::write(dir.path().join(name), format!("newmtl m\nKd {kd}\n")).is_ok())
    };
    write("a.mtl", "1 0 0");
    write("b.mtl", "0 1 0");
    let text = "mtllib a.mtl\nmtllib b.mtl\nmtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n\
                usemtl m\nf 1 2 3\n";
    let m = match parse_obj_bytes(text.as_bytes(), Path::new("x.obj"), Some(dir.path())) {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(
        m.parts[0].material.as_ref().map(|m| m.kd),
        Some([1.0, 0.0, 0.0])
    );
}

const SMALL_OBJ: &str = "mtllib a.mtl\n# comment\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1\n\
    vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\no quad\nusemtl m\nf 1/1/1 2/2/1 3/3/1 4//1\n\
    g tri\nf -4 -3 -2\nf 1 3 4 2\n";

/// Lines built from OBJ and MTL words, to reach deeper than random bytes do.
fn token_soup() -> impl Strategy<Value = String> {
    let word = prop::sample::select(vec![
        "v",
        "vt",
        "vn",
        "f",
        "l",
        "p",
        "o",
        "g",
        "s",
        "usemtl",
        "mtllib",
        "newmtl",
        "Kd",
        "Ka",
        "Ke",
        "Ns",
        "illum",
        "map_Kd",
        "d",
        "#",
        "0",
        "1",
        "2",
        "-1",
        "-2",
        "3",
        "1.5",
        "-0",
        "nan",
        "inf",
        "1e39",
        "1/1",
        "1//1",
        "1/1/1",
        "-1/-1/-1",
        "//",
        "/",
        "1/",
        "9223372036854775807",
        "-9223372036854775808",
        "4294967296",
        "1/2/3/4",
        "é",
        "\t",
    ]);
    prop::collection::vec(prop::collection::vec(word, 0..8), 0..30).prop_map(|lines| {
        lines
            .iter()
            .map(|l| l.join(" "))
            .collect::<Vec<_>>()
            .join("\n")
    })
}

fn check_ok(result: Result<ObjModel, MeshError>) -> Result<(), TestCaseError> {
    match result {
        Ok(m) => {
            prop_assert!(!m.parts.is_empty());
            for p in &m.parts {
                prop_assert!(p.triangle_count() > 0);
                prop_assert!(p.indices.iter().all(|&i| (i as usize) < p.positions.len()));
                let mesh = p.to_mesh(&NormalOptions::default(), true);
                prop_assert!(mesh.validate().is_ok());
            }
        }
        Err(e) => prop_assert!(!e.to_string().contains('\n')),
    }
    Ok(())
}

/// An MTL parses, or fails with one line naming the file; every accepted value is one the
/// scene format accepts.
fn check_mtl(bytes: &[u8]) -> Result<(), TestCaseError> {
    let mut w = Vec::new();
    match parse_mtl(Cursor::new(bytes), Path::new("r.mtl"), &mut w) {
        Ok(list) => {
            for m in list {
                let colours = [m.ka, m.kd, m.ks, m.emission.unwrap_or_default()];
                for c in colours.iter().flatten() {
                    prop_assert!(crate::numbers::colour(*c).is_ok(), "{c}");
                }
                prop_assert!(m.shininess.is_none_or(|n| n.is_finite() && n >= 0.0));
                prop_assert!(m.illum.is_none_or(|i| i <= 10));
            }
        }
        Err(e) => {
            let e = e.to_string();
            prop_assert!(e.starts_with("r.mtl:") && !e.contains('\n'), "{e}");
        }
    }
    prop_assert!(w.iter().all(|w| !w.contains('\n')));
    Ok(())
}

proptest! {
    // PROPTEST_CASES=N runs N cases instead (a long fuzzing run; see the README).
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(512)
    ))]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check_ok(parse_obj_bytes(&bytes, Path::new("r.obj"), None))?;
        check_mtl(&bytes)?;
    }

    #[test]
    fn mutated_obj_never_panics(
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0..3u8), 1..8)
    ) {
        let mut bytes = SMALL_OBJ.as_bytes().to_vec();
        for (at, byte, op) in edits {
            let i = at.index(bytes.len() + 1);
            match op {
                0 if i < bytes.len() => bytes[i] = byte,
                1 => bytes.insert(i, byte),
                _ if i < bytes.len() => { bytes.remove(i); }
                _ => bytes.push(byte),
            }
        }
        check_ok(parse_obj_bytes(&bytes, Path::new("m.obj"), None))?;
    }

    #[test]
    fn token_soup_never_panics(text in token_soup()) {
        check_ok(parse(&text))?;
        check_mtl(text.as_bytes())?;
    }
}

#[test]
fn the_unmutated_small_obj_loads() {
    let m = match parse(SMALL_OBJ) {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(m.triangle_count(), 2 + 1 + 2);
    assert_eq!(m.parts[0].file_normals.as_ref().map(Vec::len), Some(4));
}
