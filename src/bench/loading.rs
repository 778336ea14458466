//! OBJ loading and vertex normals.

use super::median_ms;

/// Loading an OBJ and computing its vertex normals (the notes' average): one file's timing.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LoadRow {
    /// The file's name (a generated icosphere's, or the user's file as given).
    pub mesh: String,
    pub triangles: usize,
    pub bytes: u64,
    pub load_ms: f64,
    pub normals_ms: f64,
}

/// Writes icospheres of 4 sizes (up to 327,680 triangles, like the 375k-triangle meshes users
/// load) as OBJ files into `dir`, then times each with [`load_timing`], median of `runs`.
pub fn loading(dir: &std::path::Path, runs: usize) -> Result<Vec<LoadRow>, crate::mesh::MeshError> {
    use std::fmt::Write as _;
    let mut rows = Vec::new();
    for subdivisions in 4..=7 {
        let mesh = crate::mesh::icosphere(subdivisions, 1.0);
        let mut text = String::with_capacity(mesh.positions.len() * 40 + mesh.indices.len() * 10);
        for p in &mesh.positions {
            let _ = writeln!(text, "v {} {} {}", p[0], p[1], p[2]);
        }
        for t in mesh.indices.chunks(3) {
            let _ = writeln!(text, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        let path = dir.join(format!("icosphere{subdivisions}.obj"));
        std::fs::write(&path, &text).map_err(|e| crate::mesh::MeshError::Read {
            path: path.clone(),
            source: crate::files::ReadError::Io(e),
        })?;
        rows.push(load_timing(&path, runs)?);
    }
    Ok(rows)
}

/// Times `mesh::load_obj` of the OBJ file at `path` and the averaged vertex normals of all its
/// parts, median of `runs` (at least 1).
pub fn load_timing(path: &std::path::Path, runs: usize) -> Result<LoadRow, crate::mesh::MeshError> {
    use std::time::Instant;
    let (mut load, mut normals) = (Vec::new(), Vec::new());
    let mut triangles = 0;
    for _ in 0..runs.max(1) {
        let started = Instant::now();
        let model = crate::mesh::load_obj(path)?;
        load.push(started.elapsed());
        let started = Instant::now();
        for part in &model.parts {
            std::hint::black_box(part.to_mesh(&crate::mesh::NormalOptions::default(), false));
        }
        normals.push(started.elapsed());
        triangles = model.triangle_count();
    }
    Ok(LoadRow {
        mesh: path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        triangles,
        bytes: std::fs::metadata(path).map(|m| m.len()).unwrap_or(0),
        load_ms: median_ms(&mut load),
        normals_ms: median_ms(&mut normals),
    })
}
