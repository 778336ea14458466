//! The TOML scene format: serde types that mirror the file, and their validation into a [`Scene`].
//!
//! Values are checked while they are read, with the checks of [`limits`] (f32-representable
//! numbers, ranges, arrays of exactly their length), so a bad value's error carries the line and
//! column of the value itself; what involves several values is checked last by
//! [`limits::check`], located at the key's value or table. Unknown keys are errors.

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
    ShaderFiles, Transform, limits,
};
use crate::mesh::{NormalMode, NormalOptions};
use crate::shading::{
    Light, LightKind, MAX_LIGHTS, Material, Preset, ShadingMethod, SpecularModel, Toon,
};

/// A number checked by `check` as it is read; TOML integers are accepted where a float is
/// expected. The checks are [`limits`]'s, so a bad value's error carries its line and column.
fn checked_number<'de, D: Deserializer<'de>>(
    deserializer: D,
    check: fn(f64) -> Result<(), String>,
) -> Result<f64, D::Error> {
    // The check runs inside the visitor, so that the error gets the value's own span.
    struct NumVisitor(fn(f64) -> Result<(), String>);
    impl NumVisitor {
        fn checked<E: de::Error>(&self, v: f64) -> Result<f64, E> {
            (self.0)(v).map(|()| v).map_err(E::custom)
        }
    }
    impl Visitor<'_> for NumVisitor {
        type Value = f64;
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("a number")
        }
        fn visit_f64<E: de::Error>(self, v: f64) -> Result<f64, E> {
            self.checked(v)
        }
        fn visit_i64<E: de::Error>(self, v: i64) -> Result<f64, E> {
            self.checked(v as f64)
        }
        fn visit_u64<E: de::Error>(self, v: u64) -> Result<f64, E> {
            self.checked(v as f64)
        }
    }
    deserializer.deserialize_any(NumVisitor(check))
}

/// Number types, each with the check of [`limits`] it is read with.
macro_rules! number_type {
    ($(#[$doc:meta] $name:ident => $check:path;)*) => {$(
        #[$doc]
        #[derive(Clone, Copy, Debug, PartialEq)]
        struct $name(f64);

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                checked_number(deserializer, $check).map($name)
            }
        }
    )*};
}

number_type! {
    /// A number that f32 represents (angles, thresholds, rotations, scales).
    Num => limits::number;
    /// Any finite number: the components of a direction, normalized in f64 before the GPU sees it.
    AnyNum => limits::finite;
    /// A number ≥ 0 (attenuation, shininess, the spot exponent).
    NonNeg => limits::non_negative;
    /// A number > 0 (the far plane).
    Positive => limits::positive;
    /// A colour channel, coefficient or intensity: 0 to 1e30.
    Colour => limits::colour;
    /// A coordinate: within ±1e15.
    Coord => limits::coordinate;
    /// A length: above 0, at most 1e15 (radius, size, near plane, ortho height).
    Length => limits::length;
}

/// An array of exactly `N` elements: too many is refused like too few.
#[derive(Clone, Copy, Debug, PartialEq)]
struct List<T, const N: usize>([T; N]);

impl<'de, T: Deserialize<'de>, const N: usize> Deserialize<'de> for List<T, N> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct ListVisitor<T, const N: usize>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for ListVisitor<T, N> {
            type Value = List<T, N>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "an array of exactly {N} elements")
            }
            fn visit_seq<A: de::SeqAccess<'de>>(self, mut seq: A) -> Result<List<T, N>, A::Error> {
                let mut items = Vec::with_capacity(N);
                while items.len() < N {
                    match seq.next_element::<T>()? {
                        Some(item) => items.push(item),
                        None => return Err(de::Error::invalid_length(items.len(), &self)),
                    }
                }
                let mut count = N;
                while seq.next_element::<de::IgnoredAny>()?.is_some() {
                    count += 1;
                }
                if count > N {
                    return Err(de::Error::invalid_length(count, &self));
                }
                <[T; N]>::try_from(items)
                    .map(List)
                    .map_err(|items| de::Error::invalid_length(items.len(), &self))
            }
        }
        deserializer.deserialize_seq(ListVisitor(std::marker::PhantomData))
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

/// Three coordinates, or any three numbers of one kind.
type Vec3<T> = List<T, 3>;

fn vec3<T: Copy + Into<f64>>(v: Vec3<T>) -> DVec3 {
    DVec3::new(v.0[0].into(), v.0[1].into(), v.0[2].into())
}

macro_rules! into_f64 {
    ($($name:ident),*) => {$(
        impl From<$name> for f64 {
            fn from(v: $name) -> f64 {
                v.0
            }
        }
    )*};
}
into_f64!(Num, AnyNum, NonNeg, Positive, Colour, Coord, Length);

fn color(v: Vec3<Colour>) -> DVec3 {
    vec3(v)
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
    shaders: Option<Spanned<ShadersFile>>,
    /// `[test]`: what `vkshade test` expects of the scene (its tolerance, per-driver goldens).
    /// The renderer does not read it; `vkshade test` checks it (src/suite/expect.rs).
    #[allow(dead_code)]
    test: Option<toml::Table>,
}

/// `[shaders]`: the scene's own GLSL stages.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ShadersFile {
    frag: Option<String>,
    vert: Option<String>,
    pipeline: Option<Spanned<String>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct ImageFile {
    width: Option<Count<1>>,
    height: Option<Count<1>>,
    background: Option<Vec3<Colour>>,
    msaa: Option<Spanned<u32>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    eye: Option<Vec3<Coord>>,
    target: Option<Vec3<Coord>>,
    up: Option<Vec3<AnyNum>>,
    fov_y_deg: Option<Spanned<Num>>,
    near: Option<Spanned<Length>>,
    far: Option<Spanned<Positive>>,
    projection: Option<ProjectionFile>,
    ortho_height: Option<Spanned<Length>>,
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
    intensity: Option<Vec3<Colour>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightFile {
    kind: Spanned<LightKind>,
    position: Option<Spanned<Vec3<Coord>>>,
    direction: Option<Spanned<Vec3<AnyNum>>>,
    intensity: Option<Vec3<Colour>>,
    attenuation: Option<Spanned<Vec3<NonNeg>>>,
    cutoff_deg: Option<Spanned<Num>>,
    inner_deg: Option<Spanned<Num>>,
    exponent: Option<NonNeg>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialFile {
    preset: Option<Preset>,
    color: Option<Vec3<Colour>>,
    ka: Option<Vec3<Colour>>,
    kd: Option<Vec3<Colour>>,
    ks: Option<Vec3<Colour>>,
    emission: Option<Vec3<Colour>>,
    shininess: Option<NonNeg>,
    specular: Option<SpecularModel>,
    toon_colors: Option<List<Vec3<Colour>, 2>>,
    toon_threshold: Option<Num>,
    highlight_color: Option<Vec3<Colour>>,
    highlight_threshold: Option<Num>,
    /// Why the material breaks the notes' parameter tips on purpose (a figure that shows n past
    /// 100, say): its warnings then say so.
    breaks_tips: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OutlineFile {
    width_px: Option<Spanned<Num>>,
    color: Option<Vec3<Colour>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct TransformFile {
    translate: Option<Vec3<Coord>>,
    rotate_deg: Option<Vec3<Num>>,
    scale: Option<Spanned<Vec3<Num>>>,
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
    size: Option<Length>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TorusFile {
    major: Option<Length>,
    minor: Option<Length>,
    segments: Option<Count<3>>,
    sides: Option<Count<3>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct IcosphereFile {
    subdivisions: Option<Spanned<Count<0>>>,
    radius: Option<Length>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereFile {
    segments: Option<Count<3>>,
    rings: Option<Count<2>>,
    radius: Option<Length>,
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
        let tips = materials[name.as_str()].tip_violations();
        let on_purpose = file.get_ref().breaks_tips.as_deref().map(str::trim);
        for tip in &tips {
            let why = match on_purpose {
                Some(reason) if !reason.is_empty() => format!("; on purpose: {reason}"),
                _ => String::new(),
            };
            warnings.push(
                at.error(
                    Some(file.span()),
                    format!("material \"{name}\": {tip}{why}"),
                )
                .to_string(),
            );
        }
        if tips.is_empty() && on_purpose.is_some() {
            warnings.push(
                at.error(
                    Some(file.span()),
                    format!(
                        "material \"{name}\": breaks_tips says why it breaks the notes' tips, but it keeps them all (remove the key)"
                    ),
                )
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

    let shaders = match &parsed.shaders {
        None => None,
        Some(shaders) => Some(parse_shaders(shaders, &at)?),
    };
    let scene = Scene {
        path: None,
        image,
        camera,
        ambient,
        lights,
        objects,
        warnings,
        shaders,
    };
    // What involves several values (the lighting equation's bound, how far objects reach, the
    // projection), and everything a scene built in code could get wrong: located at the key's
    // value or table where the file has it.
    limits::check(&scene).map_err(|e| {
        at.error(
            key_span(&parsed, &e.key),
            format!("{}: {}", e.key, e.message),
        )
    })?;
    Ok(scene)
}

/// Where the file gives `key` (`camera.near`, `lights[2].intensity`, `objects[0].transform`), or
/// the closest table above it that it gives.
fn key_span(parsed: &SceneFile, key: &str) -> Option<Range<usize>> {
    let camera = &parsed.camera;
    let index = |prefix: &str| -> Option<usize> {
        key.strip_prefix(prefix)?.split(']').next()?.parse().ok()
    };
    match key {
        "camera.near" => return camera.near.as_ref().map(|n| n.span()),
        "camera.far" => return camera.far.as_ref().map(|f| f.span()),
        "camera.fov_y_deg" => return camera.fov_y_deg.as_ref().map(|f| f.span()),
        "camera.ortho_height" => return camera.ortho_height.as_ref().map(|h| h.span()),
        _ => {}
    }
    if let Some(light) = index("lights[").and_then(|i| parsed.lights.get(i)) {
        let field = |f: &str| key.ends_with(f);
        return if field(".position") {
            light.position.as_ref().map(|p| p.span())
        } else if field(".direction") {
            light.direction.as_ref().map(|d| d.span())
        } else if field(".attenuation") {
            light.attenuation.as_ref().map(|a| a.span())
        } else {
            None
        }
        .or(Some(light.kind.span()));
    }
    if let Some(object) = index("objects[").and_then(|i| parsed.objects.get(i)) {
        let scale = object.transform.as_ref().and_then(|t| t.scale.as_ref());
        if key.contains(".transform")
            && let Some(scale) = scale
        {
            return Some(scale.span());
        }
        if key.contains(".material")
            && let Some(name) = &object.material
        {
            return Some(name.span());
        }
        return Some(object.mesh.span());
    }
    None
}

/// `[shaders]`: paths relative to the scene's folder; at least one stage.
fn parse_shaders(file: &Spanned<ShadersFile>, at: &Locator) -> Result<ShaderFiles, SceneError> {
    let shaders = file.get_ref();
    if shaders.frag.is_none() && shaders.vert.is_none() {
        return Err(at.error(
            Some(file.span()),
            "[shaders] names no stage: give frag = \"FILE.frag\" and/or vert = \"FILE.vert\"",
        ));
    }
    let base = at.file.parent().unwrap_or(Path::new(""));
    let pipeline = match &shaders.pipeline {
        None => None,
        Some(name) => Some(match name.get_ref().as_str() {
            "phong" => ShadingMethod::Phong,
            "gouraud" => ShadingMethod::Gouraud,
            other => {
                return Err(at.error(
                    Some(name.span()),
                    format!(
                        "pipeline must be \"phong\" or \"gouraud\" (the pipelines whose stages a shader may replace), not \"{other}\""
                    ),
                ));
            }
        }),
    };
    Ok(ShaderFiles {
        vertex: shaders.vert.as_ref().map(|p| base.join(p)),
        fragment: shaders.frag.as_ref().map(|p| base.join(p)),
        pipeline,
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
        near: file.near.as_ref().map_or(defaults.near, |n| n.get_ref().0),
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
    // far > near, eye ≠ target, up, near / far and the magnification: `limits::check`.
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
            // Normalized in f64, scaled first: a direction of length 1e300 is a direction.
            let Some(v) = limits::unit(vec3(*d.get_ref())) else {
                return Err(at.error(Some(d.span()), "direction must not be the zero vector"));
            };
            light.direction = v;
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
        light.attenuation = vec3(*a.get_ref());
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
            dark: file.toon_colors.map_or(toon.dark, |c| color(c.0[0])),
            light: file.toon_colors.map_or(toon.light, |c| color(c.0[1])),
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
    fn a_tip_broken_on_purpose_says_why_and_a_needless_reason_is_named() {
        let scene = |material: &str| {
            let text = format!(
                "[materials.m]\n{material}\n[[objects]]\nmesh = {{ sphere = {{}} }}\nmaterial = \"m\"\n"
            );
            parse(&text, Path::new("t.toml")).unwrap().warnings
        };
        let plain = scene("shininess = 256.0");
        assert_eq!(plain.len(), 1, "{plain:?}");
        assert!(plain[0].contains("outside [0, 100]") && !plain[0].contains("on purpose"));
        let why = scene("shininess = 256.0\nbreaks_tips = \"the strip goes to n = 256\"");
        assert_eq!(why.len(), 1, "{why:?}");
        assert!(
            why[0]
                .ends_with("(the notes: try n in [0, 100]); on purpose: the strip goes to n = 256"),
            "{}",
            why[0]
        );
        let needless = scene("shininess = 32.0\nbreaks_tips = \"no reason\"");
        assert_eq!(needless.len(), 1, "{needless:?}");
        assert!(needless[0].contains("keeps them all"), "{}", needless[0]);
        assert!(scene("shininess = 32.0").is_empty());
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
