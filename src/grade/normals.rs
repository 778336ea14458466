//! The vertex-normals exercise (`vkshade grade --normals FILE`): a student's vertex normals,
//! written as the `vn` lines of an OBJ, graded against the notes' average
//! N_v = (N₁ + N₂ + …) / |N₁ + N₂ + …| over the unit normals of the faces sharing the vertex —
//! [`smooth_normals`] with `normals = "average"`, the code vkshade shades with.
//!
//! This is a CPU exercise, graded on numbers, not pixels: a shader stage sees one vertex (or one
//! fragment) and none of its neighbours, and vkshade's shader interface gives a student's stage no
//! adjacency or storage buffer, so no shader can average the faces around a vertex. The student
//! computes the normals in any language (or by hand: the template is small) from the template's
//! positions and faces.
//!
//! A vertex passes when its normal is within [`ANGLE_DEG`] of the expected one and of unit length
//! within [`LENGTH`]. A failure's hint compares the student's normals with the mistakes that can
//! be computed: other weights (area, angle), the opposite direction, no welding of a seam, one
//! face's normal at each vertex, the right directions at the wrong length.

use std::collections::HashMap;
use std::path::Path;

use glam::DVec3;

use crate::mesh::{
    MeshError, NormalMode, NormalOptions, ObjModel, ObjPart, face_normal_f32, smooth_normals,
};

/// A vertex normal passes within this angle of the expected direction …
pub const ANGLE_DEG: f64 = 0.1;
/// … and with a length within this of 1.
pub const LENGTH: f64 = 1e-3;

/// Why an OBJ cannot be graded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum NormalsError {
    #[error(transparent)]
    Obj(#[from] MeshError),
    #[error(
        "{}: {part}: not every corner of a face has a normal (write f v//vn with a vn line for each vertex)",
        crate::escape::path(path)
    )]
    MissingNormals {
        path: std::path::PathBuf,
        part: String,
    },
}

/// The worst vertex of a failing grade.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct WorstVertex {
    pub position: [f32; 3],
    pub expected: [f32; 3],
    pub yours: [f32; 3],
    /// The angle between yours and the expected normal, in degrees.
    pub angle_deg: f64,
    /// |yours|.
    pub length: f64,
}

/// The outcome of grading an OBJ's normals.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct NormalsGrade {
    /// The vertices graded (one per distinct `v//vn` corner of the faces).
    pub vertices: usize,
    /// Those whose normal is off.
    pub wrong: usize,
    /// The vertex furthest off (by angle, then length), when any is.
    pub worst: Option<WorstVertex>,
    /// The likely mistake, when a failure fits a known one.
    pub hint: Option<String>,
}

impl NormalsGrade {
    pub fn passed(&self) -> bool {
        self.wrong == 0
    }
}

fn dvec(v: [f32; 3]) -> DVec3 {
    DVec3::from(v.map(f64::from))
}

/// The angle between two directions, in degrees (180 where either is zero or not finite).
fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    let (a, b) = (a.normalize_or_zero(), b.normalize_or_zero());
    if a == DVec3::ZERO || b == DVec3::ZERO {
        return 180.0;
    }
    a.dot(b).clamp(-1.0, 1.0).acos().to_degrees()
}

/// One part's vertices: the expected normals and other computable candidates.
struct Part<'a> {
    part: &'a ObjPart,
    yours: &'a [[f32; 3]],
    expected: Vec<[f32; 3]>,
}

impl Part<'_> {
    fn with(&self, options: NormalOptions) -> Vec<[f32; 3]> {
        smooth_normals(&self.part.positions, &self.part.indices, &options).normals
    }

    /// Whether every one of yours points along `other`'s normal of the same vertex.
    fn directions_match(&self, other: &[[f32; 3]]) -> bool {
        self.yours
            .iter()
            .zip(other)
            .all(|(y, o)| angle_deg(dvec(*y), dvec(*o)) <= ANGLE_DEG)
    }

    /// Whether `other` differs from the expected normals somewhere (so that matching it says
    /// something).
    fn differs(&self, other: &[[f32; 3]]) -> bool {
        !self.directions_match_between(other, &self.expected)
    }

    fn directions_match_between(&self, a: &[[f32; 3]], b: &[[f32; 3]]) -> bool {
        a.iter()
            .zip(b)
            .all(|(x, y)| angle_deg(dvec(*x), dvec(*y)) <= ANGLE_DEG)
    }

    /// Whether each of yours is the unit normal of one of the faces at its position.
    fn one_face_each(&self) -> bool {
        let key = |p: [f32; 3]| p.map(|c| (c + 0.0).to_bits());
        let mut faces_at: HashMap<[u32; 3], Vec<DVec3>> = HashMap::new();
        for t in self.part.indices.chunks_exact(3) {
            let p = [0, 1, 2].map(|k| self.part.positions[t[k] as usize]);
            if let Some(n) = face_normal_f32(p[0], p[1], p[2]) {
                for corner in p {
                    faces_at.entry(key(corner)).or_default().push(n);
                }
            }
        }
        self.part.positions.iter().zip(self.yours).all(|(p, y)| {
            faces_at
                .get(&key(*p))
                .is_some_and(|faces| faces.iter().any(|n| angle_deg(dvec(*y), *n) <= ANGLE_DEG))
        })
    }
}

/// The likely mistake behind wrong normals, most specific first; `None` when none fits.
fn hint(parts: &[Part]) -> Option<String> {
    let all = |f: &dyn Fn(&Part) -> bool| parts.iter().all(f);
    let lengths: Vec<f64> = parts
        .iter()
        .flat_map(|p| p.yours.iter().map(|y| dvec(*y).length()))
        .collect();
    if all(&|p| p.directions_match(&p.expected)) {
        let (lo, hi) = lengths.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), l| {
            (lo.min(*l), hi.max(*l))
        });
        return Some(format!(
            "every direction is right but |N| runs from {lo:.4} to {hi:.4}: the vertex normal is the sum divided by its length, N_v = (N₁ + N₂ + …) / |N₁ + N₂ + …|"
        ));
    }
    let flipped =
        |p: &Part| -> Vec<[f32; 3]> { p.expected.iter().map(|n| n.map(|c| -c)).collect() };
    if all(&|p| p.directions_match(&flipped(p))) {
        return Some("yours point inward, opposite to the expected normals: the faces' corners run counter-clockwise seen from outside, so (V1 − V0) × (V2 − V0) points out — check the order of the cross product".into());
    }
    let weighted = |mode| NormalOptions {
        mode,
        ..NormalOptions::default()
    };
    let fits = |options: NormalOptions| {
        let others: Vec<Vec<[f32; 3]>> = parts.iter().map(|p| p.with(options)).collect();
        let matched = parts
            .iter()
            .zip(&others)
            .all(|(p, o)| p.directions_match(o));
        let discriminates = parts.iter().zip(&others).any(|(p, o)| p.differs(o));
        matched && discriminates
    };
    if fits(weighted(NormalMode::Area)) {
        return Some("yours are area-weighted: adding the cross products (V1 − V0) × (V2 − V0) as they come weighs each face by its area; the notes add the faces' unit normals (normalize each face normal before the sum)".into());
    }
    if fits(weighted(NormalMode::Angle)) {
        return Some("yours are angle-weighted (each face by its angle at the vertex): the notes' average gives every face sharing the vertex the same weight".into());
    }
    if fits(NormalOptions {
        weld: false,
        ..NormalOptions::default()
    }) {
        return Some("vertices at the same position (a seam: the file lists the position twice) got different normals: the vertex normal averages every face at that position, whichever copy of the vertex a face uses".into());
    }
    if all(&|p| p.one_face_each()) {
        return Some("each of yours is the normal of one face at the vertex: the vertex normal averages all the faces sharing it".into());
    }
    None
}

/// Grades the `vn` normals of an OBJ already parsed from `path` (see the module's comment).
pub fn grade_model(path: &Path, model: &ObjModel) -> Result<NormalsGrade, NormalsError> {
    let mut parts = Vec::new();
    for part in &model.parts {
        let yours = part
            .file_normals
            .as_deref()
            .ok_or_else(|| NormalsError::MissingNormals {
                path: path.to_path_buf(),
                part: part.name.clone(),
            })?;
        let expected =
            smooth_normals(&part.positions, &part.indices, &NormalOptions::default()).normals;
        parts.push(Part {
            part,
            yours,
            expected,
        });
    }
    let mut vertices = 0;
    let mut wrong = 0;
    let mut worst: Option<WorstVertex> = None;
    for p in &parts {
        for ((position, yours), expected) in p.part.positions.iter().zip(p.yours).zip(&p.expected) {
            vertices += 1;
            let length = dvec(*yours).length();
            let angle = angle_deg(dvec(*yours), dvec(*expected));
            let off = !length.is_finite() || (length - 1.0).abs() > LENGTH || angle > ANGLE_DEG;
            if !off {
                continue;
            }
            wrong += 1;
            let further = worst.as_ref().is_none_or(|w| {
                (angle, (length - 1.0).abs()) > (w.angle_deg, (w.length - 1.0).abs())
            });
            if further {
                worst = Some(WorstVertex {
                    position: *position,
                    expected: *expected,
                    yours: *yours,
                    angle_deg: angle,
                    length,
                });
            }
        }
    }
    let hint = if wrong > 0 { hint(&parts) } else { None };
    Ok(NormalsGrade {
        vertices,
        wrong,
        worst,
        hint,
    })
}

/// Reads the OBJ at `path` and grades its normals ([`grade_model`]).
pub fn grade_file(path: &Path) -> Result<NormalsGrade, NormalsError> {
    let model = crate::mesh::load_obj(path)?;
    grade_model(path, &model)
}
