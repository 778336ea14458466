//! The TOML scene format: serde types that mirror the file, and their validation into a [`Scene`].
//!
//! Values are checked while they are read (finite numbers, ranges), so a bad value's error carries
//! the line and column of the value itself. Unknown keys are errors.

use std::collections::BTreeMap;
use std::fmt;
use std::ops::Range;
use std::path::Path;

use glam::DVec3;
use serde::Deserialize;
use serde::de::{self, Deserializer, Visitor};
use toml::Spanned;

use super::{
    Camera, ImageSettings, MeshSource, Normals, Object, Outline, Projection, Scene, SceneError,
    Transform,
};
use crate::mesh::{NormalMode, NormalOptions};
use crate::shading::{
    Light, LightKind, MAX_LIGHTS, Material, Preset, ShadingMethod, SpecularModel, Toon,
};

/// A finite number; TOML integers are accepted where a float is expected.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Num(f64);

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct NumVisitor;
        impl Visitor<'_> for NumVisitor {
            type Value = Num;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Num, E> {
                if v.is_finite() {
                    Ok(Num(v))
                } else {
                    Err(E::custom(format!(
                        "{v} is not allowed here: numbers must be finite"
                    )))
                }
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
        }
        deserializer.deserialize_any(NumVisitor)
    }
}

/// A number ≥ 0 (colours, coefficients, intensities, shininess).
#[derive(Clone, Copy, Debug, PartialEq)]
struct NonNeg(f64);

impl<'de> Deserialize<'de> for NonNeg {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let Num(v) = Num::deserialize(deserializer)?;
        if v < 0.0 {
            return Err(de::Error::custom(format!("must not be negative (got {v})")));
        }
        Ok(NonNeg(v))
    }
}

/// A number > 0 (radius, near plane).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Positive(f64);

impl<'de> Deserialize<'de> for Positive {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let Num(v) = Num::deserialize(deserializer)?;
        if v <= 0.0 {
            return Err(de::Error::custom(format!(
                "must be greater than 0 (got {v})"
            )));
        }
        Ok(Positive(v))
    }
}

/// A whole number ≥ MIN that fits in a u32.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Count<const MIN: u32>(u32);

impl<'de, const MIN: u32> Deserialize<'de> for Count<MIN> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let v = i64::deserialize(deserializer)?;
        if v < i64::from(MIN) {
            return Err(de::Error::custom(format!(
                "must be at least {MIN} (got {v})"
            )));
        }
        u32::try_from(v)
            .map(Count)
            .map_err(|_| de::Error::custom(format!("{v} is too large")))
    }
}

fn vec3(v: [Num; 3]) -> DVec3 {
    DVec3::new(v[0].0, v[1].0, v[2].0)
}

fn color(v: [NonNeg; 3]) -> DVec3 {
    DVec3::new(v[0].0, v[1].0, v[2].0)
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    #[serde(default)]
    image: ImageFile,
    #[serde(default)]
    camera: CameraFile,
    #[serde(default)]
    ambient: AmbientFile,
    #[serde(default)]
    lights: Vec<LightFile>,
    #[serde(default)]
    materials: BTreeMap<String, Spanned<MaterialFile>>,
    #[serde(default)]
    objects: Vec<ObjectFile>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct ImageFile {
    width: Option<Count<1>>,
    height: Option<Count<1>>,
    background: Option<[NonNeg; 3]>,
    msaa: Option<Spanned<u32>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    eye: Option<[Num; 3]>,
    target: Option<[Num; 3]>,
    up: Option<[Num; 3]>,
    fov_y_deg: Option<Spanned<Num>>,
    near: Option<Positive>,
    far: Option<Spanned<Positive>>,
    projection: Option<ProjectionFile>,
    ortho_height: Option<Spanned<Positive>>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum ProjectionFile {
    Perspective,
    Orthographic,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum NormalsFile {
    File,
    Face,
    Average,
    Area,
    Angle,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct AmbientFile {
    intensity: Option<[NonNeg; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightFile {
    kind: Spanned<LightKind>,
    position: Option<Spanned<[Num; 3]>>,
    direction: Option<Spanned<[Num; 3]>>,
    intensity: Option<[NonNeg; 3]>,
    attenuation: Option<Spanned<[NonNeg; 3]>>,
    cutoff_deg: Option<Spanned<Num>>,
    inner_deg: Option<Spanned<Num>>,
    exponent: Option<NonNeg>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialFile {
    preset: Option<Preset>,
    color: Option<[NonNeg; 3]>,
    ka: Option<[NonNeg; 3]>,
    kd: Option<[NonNeg; 3]>,
    ks: Option<[NonNeg; 3]>,
    emission: Option<[NonNeg; 3]>,
    shininess: Option<NonNeg>,
    specular: Option<SpecularModel>,
    toon_colors: Option<[[NonNeg; 3]; 2]>,
    toon_threshold: Option<Num>,
    highlight_color: Option<[NonNeg; 3]>,
    highlight_threshold: Option<Num>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OutlineFile {
    width_px: Option<Spanned<Num>>,
    color: Option<[NonNeg; 3]>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct TransformFile {
    translate: Option<[Num; 3]>,
    rotate_deg: Option<[Num; 3]>,
    scale: Option<Spanned<[Num; 3]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectFile {
    name: Option<String>,
    mesh: Spanned<MeshFile>,
    material: Option<Spanned<String>>,
    shading: Option<ShadingMethod>,
    normals: Option<Spanned<NormalsFile>>,
    crease_deg: Option<Spanned<Num>>,
    transform: Option<TransformFile>,
    outline: Option<OutlineFile>,
    #[serde(default)]
    clamp_vertex_shades: bool,
    #[serde(default)]
    two_sided: bool,
}

#[derive(Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
enum MeshFile {
    Sphere(SphereFile),
    Cube(CubeFile),
    Plane(CubeFile),
    Torus(TorusFile),
    Icosphere(IcosphereFile),
    Obj(Spanned<String>),
}

/// `cube = { size }` and `plane = { size }`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CubeFile {
    size: Option<Positive>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TorusFile {
    major: Option<Positive>,
    minor: Option<Positive>,
    segments: Option<Count<3>>,
    sides: Option<Count<3>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct IcosphereFile {
    subdivisions: Option<Spanned<Count<0>>>,
    radius: Option<Positive>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereFile {
    segments: Option<Count<3>>,
    rings: Option<Count<2>>,
    radius: Option<Positive>,
}

/// Converts byte offsets in the text to 1-based (line, column) for error messages.
struct Locator<'a> {
    text: &'a str,
    file: &'a Path,
}

impl Locator<'_> {
    fn location(&self, offset: usize) -> (usize, usize) {
        let prefix = &self.text[..offset.min(self.text.len())];
        let line = prefix.matches('\n').count() + 1;
        let line_start = prefix.rfind('\n').map_or(0, |p| p + 1);
        (line, prefix[line_start..].chars().count() + 1)
    }

    fn error(&self, span: Option<Range<usize>>, message: impl Into<String>) -> SceneError {
        SceneError {
            file: self.file.to_path_buf(),
            location: span.map(|s| self.location(s.start)),
            message: message.into(),
        }
    }
}

pub(super) fn parse(text: &str, file: &Path) -> Result<Scene, SceneError> {
    let at = Locator { text, file };
    let parsed: SceneFile = toml::from_str(text).map_err(|e| {
        // toml's own messages end in a newline and sometimes span several lines: keep one.
        let message = e.message().trim().replace('\n', "; ");
        at.error(e.span(), message)
    })?;

    let defaults = ImageSettings::default();
    let msaa = match &parsed.image.msaa {
        None => 1,
        Some(m) if [1, 4].contains(m.get_ref()) => *m.get_ref(),
        Some(m) => {
            return Err(at.error(
                Some(m.span()),
                "msaa must be 1 or 4 (the sample counts vkshade supports)",
            ));
        }
    };
    let image = ImageSettings {
        width: parsed.image.width.map_or(defaults.width, |c| c.0),
        height: parsed.image.height.map_or(defaults.height, |c| c.0),
        background: parsed.image.background.map_or(defaults.background, color),
        msaa,
    };

    let camera = parse_camera(&parsed.camera, &at)?;
    let ambient = parsed.ambient.intensity.map_or(DVec3::splat(0.2), color);

    if parsed.lights.len() > MAX_LIGHTS {
        let extra = &parsed.lights[MAX_LIGHTS];
        return Err(at.error(
            Some(extra.kind.span()),
            format!(
                "too many lights: the scene has {}, vkshade supports at most {MAX_LIGHTS}",
                parsed.lights.len()
            ),
        ));
    }
    let lights = parsed
        .lights
        .iter()
        .map(|l| parse_light(l, &at))
        .collect::<Result<Vec<_>, _>>()?;

    let materials: BTreeMap<&str, Material> = parsed
        .materials
        .iter()
        .map(|(name, m)| (name.as_str(), parse_material(m.get_ref())))
        .collect();
    // The notes' parameter tips: advice, not errors.
    let mut warnings = Vec::new();
    for (name, file) in &parsed.materials {
        for tip in materials[name.as_str()].tip_violations() {
            warnings.push(
                at.error(Some(file.span()), format!("material \"{name}\": {tip}"))
                    .to_string(),
            );
        }
    }

    let mut objects = Vec::new();
    for (index, object) in parsed.objects.iter().enumerate() {
        let material = match &object.material {
            None => Material::default(),
            Some(name) => *materials.get(name.get_ref().as_str()).ok_or_else(|| {
                let known: Vec<&str> = materials.keys().copied().collect();
                let known = if known.is_empty() {
                    "the scene defines none".to_string()
                } else {
                    format!("defined: {}", known.join(", "))
                };
                at.error(
                    Some(name.span()),
                    format!("unknown material \"{}\" ({known})", name.get_ref()),
                )
            })?,
        };
        let mesh = parse_mesh(&object.mesh, &at, &mut warnings)?;
        objects.push(Object {
            name: object
                .name
                .clone()
                .unwrap_or_else(|| format!("object {}", index + 1)),
            mesh,
            material,
            file_materials: object.material.is_none(),
            normals: parse_normals(object, &at)?,
            shading: object.shading.unwrap_or(ShadingMethod::Phong),
            outline: match &object.outline {
                None => None,
                Some(outline) => Some(parse_outline(outline, &at)?),
            },
            transform: parse_transform(object.transform.as_ref(), &at)?,
            clamp_vertex_shades: object.clamp_vertex_shades,
            two_sided: object.two_sided,
        });
    }

    Ok(Scene {
        path: None,
        image,
        camera,
        ambient,
        lights,
        objects,
        warnings,
    })
}

fn parse_camera(file: &CameraFile, at: &Locator) -> Result<Camera, SceneError> {
    let defaults = Camera::default();
    let camera = Camera {
        eye: file.eye.map_or(defaults.eye, vec3),
        target: file.target.map_or(defaults.target, vec3),
        up: file.up.map_or(defaults.up, vec3),
        fov_y_deg: file
            .fov_y_deg
            .as_ref()
            .map_or(defaults.fov_y_deg, |f| f.get_ref().0),
        near: file.near.map_or(defaults.near, |n| n.0),
        far: file.far.as_ref().map_or(defaults.far, |f| f.get_ref().0),
        projection: match file.projection {
            Some(ProjectionFile::Orthographic) => Projection::Orthographic {
                height: file.ortho_height.as_ref().map_or(2.0, |h| h.get_ref().0),
            },
            Some(ProjectionFile::Perspective) | None => {
                if let Some(h) = &file.ortho_height {
                    return Err(at.error(
                        Some(h.span()),
                        "ortho_height needs projection = \"orthographic\"",
                    ));
                }
                Projection::Perspective
            }
        },
    };
    if let Some(fov) = &file.fov_y_deg
        && !(fov.get_ref().0 > 0.0 && fov.get_ref().0 < 180.0)
    {
        return Err(at.error(
            Some(fov.span()),
            "fov_y_deg must be between 0 and 180 degrees",
        ));
    }
    if camera.far <= camera.near {
        let span = file.far.as_ref().map(|f| f.span());
        return Err(at.error(
            span,
            format!(
                "camera: far ({}) must be greater than near ({})",
                camera.far, camera.near
            ),
        ));
    }
    let forward = camera.target - camera.eye;
    if forward.length() == 0.0 {
        return Err(at.error(
            None,
            "camera: eye and target are the same point, so there is no view direction",
        ));
    }
    if forward.normalize().cross(camera.up).length() < 1e-9 {
        return Err(at.error(
            None,
            "camera: up is zero or parallel to the view direction (target − eye)",
        ));
    }
    Ok(camera)
}

fn parse_light(file: &LightFile, at: &Locator) -> Result<Light, SceneError> {
    let kind = *file.kind.get_ref();
    let name = kind.name();
    let kind_span = Some(file.kind.span());
    let mut light = Light::new(kind);
    if let Some(intensity) = file.intensity {
        light.intensity = color(intensity);
    }
    let refuse = |present: bool, span: Option<Range<usize>>, key: &str| -> Result<(), SceneError> {
        if present {
            Err(at.error(span, format!("a {name} light has no `{key}`")))
        } else {
            Ok(())
        }
    };

    let needs_position = kind != LightKind::Directional;
    let needs_direction = kind != LightKind::Point;
    match &file.position {
        Some(p) if needs_position => light.position = vec3(*p.get_ref()),
        Some(p) => refuse(true, Some(p.span()), "position")?,
        None if needs_position => {
            return Err(at.error(kind_span, format!("a {name} light needs a `position`")));
        }
        None => {}
    }
    match &file.direction {
        Some(d) if needs_direction => {
            let v = vec3(*d.get_ref());
            if v.length() == 0.0 {
                return Err(at.error(Some(d.span()), "direction must not be the zero vector"));
            }
            light.direction = v.normalize();
        }
        Some(d) => refuse(true, Some(d.span()), "direction")?,
        None if needs_direction => {
            return Err(at.error(kind_span, format!("a {name} light needs a `direction`")));
        }
        None => {}
    }
    if let Some(a) = &file.attenuation {
        refuse(
            kind == LightKind::Directional,
            Some(a.span()),
            "attenuation",
        )?;
        light.attenuation = color(*a.get_ref());
        if light.attenuation == DVec3::ZERO {
            return Err(at.error(Some(a.span()), "attenuation [c, l, q] must not be all zero"));
        }
    }
    let is_spot = kind == LightKind::Spot;
    if let Some(c) = &file.cutoff_deg {
        refuse(!is_spot, Some(c.span()), "cutoff_deg")?;
        if !(0.0..=90.0).contains(&c.get_ref().0) {
            return Err(at.error(
                Some(c.span()),
                "cutoff_deg must be between 0 and 90 degrees",
            ));
        }
        light.cutoff_deg = c.get_ref().0;
    }
    light.inner_deg = light.cutoff_deg;
    if let Some(i) = &file.inner_deg {
        refuse(!is_spot, Some(i.span()), "inner_deg")?;
        if !(0.0..=light.cutoff_deg).contains(&i.get_ref().0) {
            return Err(at.error(Some(i.span()), "inner_deg must be between 0 and cutoff_deg"));
        }
        light.inner_deg = i.get_ref().0;
    }
    if let Some(e) = file.exponent {
        refuse(!is_spot, kind_span, "exponent")?;
        light.exponent = e.0;
    }
    Ok(light)
}

fn parse_mesh(
    file: &Spanned<MeshFile>,
    at: &Locator,
    warnings: &mut Vec<String>,
) -> Result<MeshSource, SceneError> {
    Ok(match file.get_ref() {
        MeshFile::Sphere(sphere) => {
            let segments = sphere.segments.map_or(64, |c| c.0);
            MeshSource::Sphere {
                segments,
                rings: sphere.rings.map_or((segments / 2).max(2), |c| c.0),
                radius: sphere.radius.map_or(1.0, |r| r.0),
            }
        }
        MeshFile::Cube(cube) => MeshSource::Cube {
            size: cube.size.map_or(1.0, |s| s.0),
        },
        MeshFile::Plane(plane) => MeshSource::Plane {
            size: plane.size.map_or(2.0, |s| s.0),
        },
        MeshFile::Torus(torus) => MeshSource::Torus {
            major: torus.major.map_or(1.0, |r| r.0),
            minor: torus.minor.map_or(0.3, |r| r.0),
            segments: torus.segments.map_or(48, |c| c.0),
            sides: torus.sides.map_or(24, |c| c.0),
        },
        MeshFile::Icosphere(ico) => {
            let subdivisions = ico.subdivisions.as_ref().map_or(3, |s| s.get_ref().0);
            if subdivisions > crate::mesh::ICOSPHERE_MAX_SUBDIVISIONS {
                let span = ico.subdivisions.as_ref().map(|s| s.span());
                return Err(at.error(
                    span,
                    format!(
                        "subdivisions must be at most {}",
                        crate::mesh::ICOSPHERE_MAX_SUBDIVISIONS
                    ),
                ));
            }
            MeshSource::Icosphere {
                subdivisions,
                radius: ico.radius.map_or(1.0, |r| r.0),
            }
        }
        MeshFile::Obj(relative) => {
            // Relative to the scene file's folder.
            let base = at.file.parent().unwrap_or(Path::new(""));
            let path = base.join(relative.get_ref());
            let model = crate::mesh::load_obj(&path).map_err(|e| {
                at.error(Some(relative.span()), format!("cannot load the mesh: {e}"))
            })?;
            warnings.extend(model.warnings.iter().cloned());
            MeshSource::Obj {
                path,
                model: std::sync::Arc::new(model),
            }
        }
    })
}

fn parse_normals(object: &ObjectFile, at: &Locator) -> Result<Normals, SceneError> {
    let crease = match &object.crease_deg {
        Some(c) if !(0.0..=180.0).contains(&c.get_ref().0) => {
            return Err(at.error(
                Some(c.span()),
                "crease_deg must be between 0 and 180 degrees",
            ));
        }
        c => c.as_ref().map(|c| c.get_ref().0),
    };
    let computed = |mode| {
        Normals::Computed(NormalOptions {
            mode,
            crease_deg: crease,
            ..NormalOptions::default()
        })
    };
    Ok(
        match object.normals.as_ref().map(|n| (*n.get_ref(), n.span())) {
            None if crease.is_some() => computed(NormalMode::Average),
            None | Some((NormalsFile::File, _)) | Some((NormalsFile::Face, _))
                if crease.is_some() =>
            {
                let span = object.normals.as_ref().map(|n| n.span());
                return Err(at.error(
                    span,
                    "crease_deg applies to computed normals: average, area or angle",
                ));
            }
            None | Some((NormalsFile::File, _)) => Normals::File,
            Some((NormalsFile::Face, _)) => Normals::Face,
            Some((NormalsFile::Average, _)) => computed(NormalMode::Average),
            Some((NormalsFile::Area, _)) => computed(NormalMode::Area),
            Some((NormalsFile::Angle, _)) => computed(NormalMode::Angle),
        },
    )
}

fn parse_outline(file: &OutlineFile, at: &Locator) -> Result<Outline, SceneError> {
    let defaults = Outline::default();
    let width_px = match &file.width_px {
        Some(w) if !(0.0..=64.0).contains(&w.get_ref().0) => {
            return Err(at.error(Some(w.span()), "width_px must be between 0 and 64 pixels"));
        }
        w => w.as_ref().map_or(defaults.width_px, |w| w.get_ref().0),
    };
    Ok(Outline {
        width_px,
        color: file.color.map_or(defaults.color, color),
    })
}

fn parse_transform(file: Option<&TransformFile>, at: &Locator) -> Result<Transform, SceneError> {
    let mut transform = Transform::default();
    let Some(file) = file else {
        return Ok(transform);
    };
    transform.translate = file.translate.map_or(transform.translate, vec3);
    transform.rotate_deg = file.rotate_deg.map_or(transform.rotate_deg, vec3);
    if let Some(scale) = &file.scale {
        transform.scale = vec3(*scale.get_ref());
        if transform.scale.x * transform.scale.y * transform.scale.z == 0.0 {
            return Err(at.error(
                Some(scale.span()),
                "scale must not be zero on any axis (the object would be flat and its normals undefined)",
            ));
        }
    }
    Ok(transform)
}

/// A material: its preset (plastic by default) in its colour (white by default), then each field
/// the file gives overrides the preset's.
fn parse_material(file: &MaterialFile) -> Material {
    let preset = file.preset.unwrap_or(Preset::Plastic);
    let defaults = preset.material(file.color.map_or(DVec3::ONE, color));
    let kd = file.kd.map_or(defaults.kd, color);
    let toon = Toon::from_kd(kd);
    Material {
        ka: file.ka.map_or(defaults.ka, color),
        kd,
        ks: file.ks.map_or(defaults.ks, color),
        emission: file.emission.map_or(defaults.emission, color),
        shininess: file.shininess.map_or(defaults.shininess, |n| n.0),
        specular: file.specular.unwrap_or(SpecularModel::Phong),
        toon: Toon {
            dark: file.toon_colors.map_or(toon.dark, |c| color(c[0])),
            light: file.toon_colors.map_or(toon.light, |c| color(c[1])),
            highlight: file.highlight_color.map_or(toon.highlight, color),
            threshold: file.toon_threshold.map_or(toon.threshold, |t| t.0),
            highlight_threshold: file
                .highlight_threshold
                .map_or(toon.highlight_threshold, |t| t.0),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> SceneError {
        parse(text, Path::new("t.toml")).expect_err("should fail")
    }

    #[test]
    fn the_example_of_the_issue_parses() {
        let text =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/sphere.toml"))
                .unwrap();
        let scene = parse(&text, Path::new("sphere.toml")).unwrap();
        assert_eq!(scene.lights.len(), 2);
        assert_eq!(
            scene.objects[0].mesh,
            MeshSource::Sphere {
                segments: 64,
                rings: 32,
                radius: 1.0
            }
        );
        assert_eq!(scene.objects[0].material.shininess, 32.0);
    }

    #[test]
    fn unknown_key_names_line_and_column() {
        let e = err("[image]\nwidth = 4\nwidht = 5\n");
        assert_eq!(e.location, Some((3, 1)));
        assert!(e.message.contains("unknown field `widht`"), "{e}");
    }

    #[test]
    fn nan_and_negative_sizes_are_refused_where_they_stand() {
        let e = err("[camera]\neye = [0, nan, 3]\n");
        assert_eq!(e.location.map(|l| l.0), Some(2));
        assert!(e.message.contains("finite"), "{e}");
        let e = err("[image]\nwidth = 0\n");
        assert!(e.message.contains("at least 1"), "{e}");
    }

    #[test]
    fn unknown_material_lists_the_defined_ones() {
        let e = err("[materials.red]\n[[objects]]\nmesh = { sphere = {} }\nmaterial = \"blue\"\n");
        assert_eq!(e.location, Some((4, 12)));
        assert!(
            e.message
                .contains("unknown material \"blue\" (defined: red)"),
            "{e}"
        );
    }

    #[test]
    fn too_many_lights_names_the_limit() {
        let light = "[[lights]]\nkind = \"directional\"\ndirection = [0, 0, -1]\n";
        let e = err(&light.repeat(MAX_LIGHTS + 1));
        assert!(e.message.contains("at most 16"), "{e}");
    }

    #[test]
    fn degenerate_camera_is_an_error() {
        assert!(
            err("[camera]\neye = [0, 0, 0]\ntarget = [0, 0, 0]\n")
                .message
                .contains("same point")
        );
        assert!(
            err("[camera]\neye = [0, 2, 0]\nup = [0, 1, 0]\n")
                .message
                .contains("parallel")
        );
    }
}
