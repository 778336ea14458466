//! The numbers a scene may hold, and the check of a whole scene against them
//! ([`Scene::validate`](super::Scene::validate)).
//!
//! The GPU computes in f32. A number that is finite in f64 can be infinite in f32 (1e39), or so
//! small that it becomes 0 or loses its precision (1e-39); and numbers that are each fine can
//! multiply into an infinity (an intensity of 1e30 times a k_d of 1e10), or a NaN once an
//! infinity meets a zero. So every number of a scene must be representable in f32 (0 or a
//! normal f32: magnitude 1.2e-38 to 3.4e38), and beyond that:
//!
//! | what | limit | why |
//! |---|---|---|
//! | colours, coefficients, intensities (k_a, k_d, k_s, I_emit, I_a, I_l, background, toon and outline colours) | 0 to [`MAX_RADIANCE`] = 1e30 | with the next row, every value the shaders add up stays below 1e30: 8 orders of magnitude of f32 headroom for sums, interpolation and multisample resolves |
//! | what the lighting equation can add up to on any material: I_emit + k_a I_a + Σ f_rad I_l (k_d + k_s), with f_rad at its largest (1 / the attenuation's smallest denominator) | [`MAX_RADIANCE`] | checked per object and material; refused naming the term that dominates |
//! | coordinates and lengths (eye, target, light positions, translations, radii, sizes, near, ortho height), and how far any object reaches from the origin | ±[`MAX_EXTENT`] = 1e15 | view-space distances stay below 4e15, their squares (the attenuation's d²) below 1e31, and projected coordinates finite |
//! | the projection's magnification (1 / tan(fov_y / 2), or 2 / ortho_height) | at most [`MAX_MAGNIFICATION`] = 1e8 | times the image's aspect and the coordinates above, clip coordinates stay within f32 |
//! | near / far | at least [`MIN_DEPTH_RATIO`] = 1e-30 | reversed-Z depth of the farthest point is about near / far: below f32's normal range it would be 0, the cleared depth, and nothing would be drawn |
//! | directions and `up` | any finite non-zero vector | normalized in f64 before they are converted, so their length does not matter |
//!
//! How many triangles a mesh may have is not a number of the scene's: it depends on the memory
//! of the machine that renders it (`render::budget` checks it before anything is built).
//!
//! The TOML reader checks each value with the functions here as it reads it (so the error names
//! its line and column); [`check`] checks a whole [`Scene`], however it was made.

use glam::{DMat4, DVec3};

use super::{Camera, MeshSource, Normals, Object, Projection, Scene};
use crate::shading::reference::{MIN_ATTENUATION_DENOMINATOR, MIN_LIGHT_DISTANCE};
use crate::shading::{LightKind, MAX_LIGHTS, Material};

pub use crate::numbers::{
    F32_MAX, MAX_EXTENT, MAX_RADIANCE, colour, coordinate, finite, length, non_negative, number,
    positive, show, unit,
};

/// The largest magnification of the projection: 1 / tan(fov_y / 2), or 2 / ortho_height.
pub const MAX_MAGNIFICATION: f64 = 1e8;
/// The smallest near / far.
pub const MIN_DEPTH_RATIO: f64 = 1e-30;

/// Why a scene is not valid: the key (`lights[2].intensity`, `objects[1] "ball".transform.scale`)
/// and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct Invalid {
    pub key: String,
    pub message: String,
}

fn invalid(key: impl Into<String>, message: impl Into<String>) -> Invalid {
    Invalid {
        key: key.into(),
        message: message.into(),
    }
}

/// Checks each of `values` with `check`, naming `key` (and the element, for several).
fn each(key: &str, values: &[f64], check: fn(f64) -> Result<(), String>) -> Result<(), Invalid> {
    for (i, &v) in values.iter().enumerate() {
        check(v).map_err(|m| {
            let key = if values.len() > 1 {
                format!("{key}[{i}]")
            } else {
                key.to_string()
            };
            invalid(key, m)
        })?;
    }
    Ok(())
}

fn rgb(key: &str, v: DVec3) -> Result<(), Invalid> {
    each(key, &v.to_array(), colour)
}

/// Checks everything [`Scene::validate`](super::Scene::validate) promises (see the module's
/// table).
pub fn check(scene: &Scene) -> Result<(), Invalid> {
    let image = &scene.image;
    if image.width == 0 || image.height == 0 {
        return Err(invalid("image", "width and height must be at least 1"));
    }
    if ![1, 4].contains(&image.msaa) {
        return Err(invalid(
            "image.msaa",
            "must be 1 or 4 (the sample counts vkshade supports)",
        ));
    }
    rgb("image.background", image.background)?;
    check_camera(
        &scene.camera,
        f64::from(image.width) / f64::from(image.height),
    )?;
    rgb("ambient.intensity", scene.ambient)?;

    if scene.lights.len() > MAX_LIGHTS {
        return Err(invalid(
            "lights",
            format!(
                "too many lights: the scene has {}, vkshade supports at most {MAX_LIGHTS}",
                scene.lights.len()
            ),
        ));
    }
    // What each light can deliver to a surface at most: I_l times the largest f_rad.
    let mut delivered = Vec::new();
    for (i, light) in scene.lights.iter().enumerate() {
        let key = format!("lights[{i}]");
        let k = |field: &str| format!("{key}.{field}");
        rgb(&k("intensity"), light.intensity)?;
        if light.kind != LightKind::Directional {
            each(&k("position"), &light.position.to_array(), coordinate)?;
            each(
                &k("attenuation"),
                &light.attenuation.to_array(),
                non_negative,
            )?;
            if light.attenuation == DVec3::ZERO {
                return Err(invalid(
                    k("attenuation"),
                    "attenuation [c, l, q] must not be all zero",
                ));
            }
        }
        if light.kind != LightKind::Point {
            each(&k("direction"), &light.direction.to_array(), finite)?;
            if unit(light.direction).is_none() {
                return Err(invalid(
                    k("direction"),
                    "direction must not be the zero vector",
                ));
            }
        }
        if light.kind == LightKind::Spot {
            if !(0.0..=90.0).contains(&light.cutoff_deg) {
                return Err(invalid(
                    k("cutoff_deg"),
                    "cutoff_deg must be between 0 and 90 degrees",
                ));
            }
            if !(0.0..=light.cutoff_deg).contains(&light.inner_deg) {
                return Err(invalid(
                    k("inner_deg"),
                    "inner_deg must be between 0 and cutoff_deg",
                ));
            }
            non_negative(light.exponent).map_err(|m| invalid(k("exponent"), m))?;
        }
        let f_rad = if light.kind == LightKind::Directional {
            1.0
        } else {
            let [c, l, q] = light.attenuation.to_array();
            let d = MIN_LIGHT_DISTANCE;
            1.0 / (c + l * d + q * d * d).max(MIN_ATTENUATION_DENOMINATOR)
        };
        let most = light.intensity * f_rad.max(1.0);
        if most.max_element() > MAX_RADIANCE {
            return Err(invalid(
                k("intensity"),
                format!(
                    "with its attenuation the light can deliver {} (f_rad up to {} within {} of it), more than the 1e30 the lighting equation may reach in f32",
                    show(most.max_element()),
                    show(f_rad),
                    show(MIN_LIGHT_DISTANCE)
                ),
            ));
        }
        delivered.push(most);
    }
    let total: DVec3 = delivered.iter().copied().sum();
    if total.max_element() > MAX_RADIANCE {
        return Err(invalid(
            "lights",
            format!(
                "together the lights can deliver {}, more than the 1e30 the lighting equation may reach in f32",
                show(total.max_element())
            ),
        ));
    }

    for (i, object) in scene.objects.iter().enumerate() {
        check_object(scene, object, &format!("objects[{i}]"), &delivered)?;
    }
    Ok(())
}

fn check_camera(camera: &Camera, aspect: f64) -> Result<(), Invalid> {
    each("camera.eye", &camera.eye.to_array(), coordinate)?;
    each("camera.target", &camera.target.to_array(), coordinate)?;
    each("camera.up", &camera.up.to_array(), finite)?;
    number(camera.fov_y_deg).map_err(|m| invalid("camera.fov_y_deg", m))?;
    if !(camera.fov_y_deg > 0.0 && camera.fov_y_deg < 180.0) {
        return Err(invalid(
            "camera.fov_y_deg",
            "fov_y_deg must be between 0 and 180 degrees",
        ));
    }
    length(camera.near).map_err(|m| invalid("camera.near", m))?;
    positive(camera.far).map_err(|m| invalid("camera.far", m))?;
    if camera.far <= camera.near {
        return Err(invalid(
            "camera.far",
            format!(
                "camera: far ({}) must be greater than near ({})",
                show(camera.far),
                show(camera.near)
            ),
        ));
    }
    if camera.near / camera.far < MIN_DEPTH_RATIO {
        return Err(invalid(
            "camera.near",
            format!(
                "near / far = {} is below 1e-30: the depth of distant points would underflow f32 and nothing would be drawn",
                show(camera.near / camera.far)
            ),
        ));
    }
    let (magnification, key) = match camera.projection {
        Projection::Perspective => (
            1.0 / (camera.fov_y_deg.to_radians() / 2.0).tan(),
            "camera.fov_y_deg",
        ),
        Projection::Orthographic { height } => {
            length(height).map_err(|m| invalid("camera.ortho_height", m))?;
            (2.0 / height, "camera.ortho_height")
        }
    };
    if magnification > MAX_MAGNIFICATION {
        return Err(invalid(
            key,
            format!(
                "the projection magnifies {} times, more than the 1e8 f32 coordinates allow",
                show(magnification)
            ),
        ));
    }
    let forward = camera.target - camera.eye;
    let Some(forward) = unit(forward) else {
        return Err(invalid(
            "camera",
            "camera: eye and target are the same point, so there is no view direction",
        ));
    };
    if unit(camera.up).is_none_or(|up| forward.cross(up).length() < 1e-9) {
        return Err(invalid(
            "camera.up",
            "camera: up is zero or parallel to the view direction (target − eye)",
        ));
    }
    // The matrices as the GPU gets them.
    let projection = camera.projection(aspect);
    if !matrix_fits_f32(&projection) {
        return Err(invalid(
            "camera",
            "the projection is not representable in f32",
        ));
    }
    Ok(())
}

/// Every entry finite in f32.
fn matrix_fits_f32(m: &DMat4) -> bool {
    m.to_cols_array().iter().all(|&v| v.abs() <= F32_MAX)
}

/// How far from its origin `mesh` reaches, in model space.
fn model_radius(mesh: &MeshSource) -> f64 {
    match mesh {
        MeshSource::Sphere { radius, .. } | MeshSource::Icosphere { radius, .. } => *radius,
        MeshSource::Cube { size } => size / 2.0 * 3f64.sqrt(),
        MeshSource::Plane { size } => size / 2.0 * 2f64.sqrt(),
        MeshSource::Torus { major, minor, .. } => major + minor,
        MeshSource::Obj { model, .. } => model.radius(),
        MeshSource::Inline(mesh) => mesh
            .positions
            .iter()
            .map(|p| DVec3::from_array(p.map(f64::from)).length())
            .fold(0.0, f64::max),
    }
}

fn check_object(
    scene: &Scene,
    object: &Object,
    key: &str,
    delivered: &[DVec3],
) -> Result<(), Invalid> {
    let k = |field: &str| format!("{key}.{field}");
    let named = |m: String| format!("object \"{}\": {m}", object.name);
    let invalid = |key: String, m: String| invalid(key, named(m));
    match &object.mesh {
        MeshSource::Sphere {
            segments,
            rings,
            radius,
        } => {
            if *segments < 3 || *rings < 2 {
                return Err(invalid(
                    k("mesh"),
                    "a sphere needs at least 3 segments and 2 rings".into(),
                ));
            }
            length(*radius).map_err(|m| invalid(k("mesh.radius"), m))?;
        }
        MeshSource::Cube { size } | MeshSource::Plane { size } => {
            length(*size).map_err(|m| invalid(k("mesh.size"), m))?;
        }
        MeshSource::Torus {
            major,
            minor,
            segments,
            sides,
        } => {
            if *segments < 3 || *sides < 3 {
                return Err(invalid(
                    k("mesh"),
                    "a torus needs at least 3 segments and 3 sides".into(),
                ));
            }
            length(*major).map_err(|m| invalid(k("mesh.major"), m))?;
            length(*minor).map_err(|m| invalid(k("mesh.minor"), m))?;
        }
        MeshSource::Icosphere {
            subdivisions,
            radius,
        } => {
            if *subdivisions > crate::mesh::ICOSPHERE_MAX_SUBDIVISIONS {
                return Err(invalid(
                    k("mesh.subdivisions"),
                    format!(
                        "subdivisions must be at most {}",
                        crate::mesh::ICOSPHERE_MAX_SUBDIVISIONS
                    ),
                ));
            }
            length(*radius).map_err(|m| invalid(k("mesh.radius"), m))?;
        }
        MeshSource::Inline(mesh) => {
            mesh.validate()
                .map_err(|e| invalid(k("mesh"), format!("the inline mesh: {e}")))?;
        }
        MeshSource::Obj { .. } => {}
    }
    let t = &object.transform;
    let named_each = |field: &str, v: DVec3, check: fn(f64) -> Result<(), String>| {
        each(&k(field), &v.to_array(), check).map_err(|e| invalid(e.key, e.message))
    };
    named_each("transform.translate", t.translate, coordinate)?;
    named_each("transform.rotate_deg", t.rotate_deg, number)?;
    named_each("transform.scale", t.scale, number)?;
    if t.scale.x * t.scale.y * t.scale.z == 0.0 {
        return Err(invalid(
            k("transform.scale"),
            "scale must not be zero on any axis (the object would be flat and its normals undefined)".into(),
        ));
    }
    let reach = t.translate.length() + t.scale.abs().max_element() * model_radius(&object.mesh);
    if reach > MAX_EXTENT {
        return Err(invalid(
            k("transform"),
            format!(
                "the object reaches {} from the origin, farther than the 1e15 f32 coordinates allow",
                show(reach)
            ),
        ));
    }
    if let Normals::Computed(options) = object.normals
        && let Some(crease) = options.crease_deg
        && !(0.0..=180.0).contains(&crease)
    {
        return Err(invalid(
            k("crease_deg"),
            "crease_deg must be between 0 and 180 degrees".into(),
        ));
    }
    if let Some(outline) = &object.outline {
        if !(0.0..=64.0).contains(&outline.width_px) {
            return Err(invalid(
                k("outline.width_px"),
                "width_px must be between 0 and 64 pixels".into(),
            ));
        }
        rgb(&k("outline.color"), outline.color).map_err(|e| invalid(e.key, e.message))?;
    }
    let own = object.file_materials && matches!(object.mesh, MeshSource::Obj { .. });
    for material in object.part_materials() {
        let name = if own {
            "a material of its MTL file".to_string()
        } else {
            "its material".to_string()
        };
        check_material(&material, scene.ambient, delivered).map_err(|(field, m)| {
            invalid(k(&format!("material.{field}")), format!("{name}: {m}"))
        })?;
    }
    Ok(())
}

/// A material's own values, and the largest value the lighting equation can reach with it
/// under `ambient` and lights that deliver `delivered`: (the field to blame, the message).
fn check_material(
    material: &Material,
    ambient: DVec3,
    delivered: &[DVec3],
) -> Result<(), (String, String)> {
    let fields = [
        ("ka", material.ka),
        ("kd", material.kd),
        ("ks", material.ks),
        ("emission", material.emission),
        ("toon_colors[0]", material.toon.dark),
        ("toon_colors[1]", material.toon.light),
        ("highlight_color", material.toon.highlight),
    ];
    for (field, v) in fields {
        for c in v.to_array() {
            colour(c).map_err(|m| (field.to_string(), m))?;
        }
    }
    non_negative(material.shininess).map_err(|m| ("shininess".to_string(), m))?;
    number(material.toon.threshold).map_err(|m| ("toon_threshold".to_string(), m))?;
    number(material.toon.highlight_threshold)
        .map_err(|m| ("highlight_threshold".to_string(), m))?;

    // The equation's largest value, term by term (every channel at once).
    let mut terms = vec![
        ("emission".to_string(), material.emission),
        ("ka".to_string(), material.ka * ambient),
    ];
    for (i, light) in delivered.iter().enumerate() {
        terms.push((
            format!("kd, ks (with lights[{i}])"),
            *light * (material.kd + material.ks),
        ));
    }
    let total: DVec3 = terms.iter().map(|(_, v)| *v).sum();
    if total.max_element() > MAX_RADIANCE {
        let (field, _) = terms
            .iter()
            .max_by(|a, b| a.1.max_element().total_cmp(&b.1.max_element()))
            .cloned()
            .unwrap_or_default();
        return Err((
            field,
            format!(
                "the lighting equation can reach {} with it, more than 1e30 (f32 on the GPU): lower the intensities or the coefficients",
                show(total.max_element())
            ),
        ));
    }
    Ok(())
}

/// [`Scene::validate`](super::Scene::validate) on scenes built in code.
#[cfg(test)]
mod scene_tests {
    use super::*;
    use crate::mesh::Mesh;
    use crate::shading::Light;
    use std::sync::Arc;

    fn scene() -> Scene {
        let mut scene = Scene::default();
        scene.lights.push(Light::new(LightKind::Directional));
        scene.objects.push(Object::new(
            "ball",
            MeshSource::Sphere {
                segments: 16,
                rings: 8,
                radius: 1.0,
            },
        ));
        scene
    }

    #[test]
    fn the_default_scene_and_a_built_one_are_valid() {
        assert_eq!(Scene::default().validate(), Ok(()));
        assert_eq!(scene().validate(), Ok(()));
        // And every scene the file format makes.
        let read = Scene::from_toml(include_str!("../../scenes/sphere.toml"), "sphere.toml");
        assert_eq!(read.map(|s| s.validate()), Ok(Ok(())));
    }

    #[test]
    fn each_broken_rule_names_its_key() {
        type Break = Box<dyn Fn(&mut Scene)>;
        let cases: Vec<(Break, &str)> = vec![
            (Box::new(|s| s.image.width = 0), "image"),
            (Box::new(|s| s.image.msaa = 2), "image.msaa"),
            (Box::new(|s| s.camera.near = 0.0), "camera"),
            (Box::new(|s| s.camera.target = s.camera.eye), "camera"),
            (Box::new(|s| s.ambient = DVec3::NAN), "ambient.intensity"),
            (
                Box::new(|s| s.lights[0].intensity = DVec3::new(-1.0, 0.0, 0.0)),
                "lights[0].intensity",
            ),
            (
                Box::new(|s| s.lights[0].direction = DVec3::ZERO),
                "lights[0].direction",
            ),
            (
                Box::new(|s| s.lights = vec![Light::new(LightKind::Point); MAX_LIGHTS + 1]),
                "too many lights",
            ),
            (
                Box::new(|s| s.objects[0].material.shininess = f64::INFINITY),
                "objects[0].material.shininess",
            ),
            (
                Box::new(|s| s.objects[0].transform.scale.y = 0.0),
                "transform.scale",
            ),
            (
                Box::new(|s| {
                    s.objects[0].mesh = MeshSource::Inline(Arc::new(Mesh {
                        positions: vec![[0.0; 3]; 3],
                        normals: vec![[0.0, 0.0, 1.0]; 3],
                        indices: vec![0, 1, 7],
                    }))
                }),
                "uses vertex 7",
            ),
        ];
        for (break_it, says) in cases {
            let mut s = scene();
            break_it(&mut s);
            let error = s.validate().expect_err(says);
            assert!(error.to_string().contains(says), "{says}: {error}");
            assert!(error.to_string().starts_with("(scene): "), "{error}");
        }
    }
}
