//! The rules every scene obeys, checked on the built scene: a scene made in code goes through
//! the same checks as one read from a file (whose parser also checks them, with the line and
//! column of the value). `Renderer::prepare` checks every scene it is given.

use std::path::PathBuf;

use glam::DVec3;

use super::{MeshSource, Normals, Object, Projection, Scene, SceneError};
use crate::mesh::ICOSPHERE_MAX_SUBDIVISIONS;
use crate::shading::{Light, LightKind, MAX_LIGHTS, Material};

/// `what` is wrong at `key` (a path into the scene, such as `lights[1].intensity`).
fn wrong(scene: &Scene, key: String, what: impl std::fmt::Display) -> SceneError {
    SceneError {
        file: scene
            .path
            .clone()
            .unwrap_or_else(|| PathBuf::from("(scene)")),
        location: None,
        message: format!("{key}: {what}"),
    }
}

fn finite(v: DVec3) -> bool {
    v.is_finite()
}

fn colour(v: DVec3) -> bool {
    v.is_finite() && v.min_element() >= 0.0
}

impl Scene {
    /// Checks the scene against the rules of the scene format (`README`, "Scene files"): sizes,
    /// sample counts, the camera, at most [`MAX_LIGHTS`] lights, finite numbers, non-negative
    /// colours and coefficients, meshes whose parameters make triangles and whose indices are in
    /// range. The error names the key that breaks a rule.
    pub fn validate(&self) -> Result<(), SceneError> {
        let err = |key: &str, what: &str| Err(wrong(self, key.to_string(), what));
        let image = &self.image;
        if image.width == 0 || image.height == 0 {
            return err("image", "width and height must be at least 1");
        }
        if ![1, 4].contains(&image.msaa) {
            return err(
                "image.msaa",
                "must be 1 or 4 (the sample counts vkshade supports)",
            );
        }
        if !colour(image.background) {
            return err("image.background", "must be finite and not negative");
        }
        self.validate_camera()?;
        if !colour(self.ambient) {
            return err("ambient.intensity", "must be finite and not negative");
        }
        if self.lights.len() > MAX_LIGHTS {
            return Err(wrong(
                self,
                "lights".into(),
                format!(
                    "too many lights: the scene has {}, vkshade supports at most {MAX_LIGHTS}",
                    self.lights.len()
                ),
            ));
        }
        for (i, light) in self.lights.iter().enumerate() {
            validate_light(light)
                .map_err(|(key, what)| wrong(self, format!("lights[{i}].{key}"), what))?;
        }
        for (i, object) in self.objects.iter().enumerate() {
            validate_object(object).map_err(|(key, what)| {
                wrong(self, format!("objects[{i}] ({}).{key}", object.name), what)
            })?;
        }
        Ok(())
    }

    fn validate_camera(&self) -> Result<(), SceneError> {
        let c = &self.camera;
        let err = |what: &str| Err(wrong(self, "camera".into(), what));
        if !(finite(c.eye) && finite(c.target) && finite(c.up)) {
            return err("eye, target and up must be finite");
        }
        if !(c.fov_y_deg > 0.0 && c.fov_y_deg < 180.0) {
            return err("fov_y_deg must be between 0 and 180 degrees");
        }
        if !(c.near.is_finite() && c.near > 0.0 && c.far.is_finite() && c.far > c.near) {
            return err("near must be greater than 0 and far greater than near (both finite)");
        }
        if let Projection::Orthographic { height } = c.projection
            && !(height.is_finite() && height > 0.0)
        {
            return err("ortho_height must be greater than 0");
        }
        let forward = c.target - c.eye;
        if forward.length() == 0.0 {
            return err("eye and target are the same point, so there is no view direction");
        }
        if forward.normalize().cross(c.up).length() < 1e-9 {
            return err("up is zero or parallel to the view direction (target − eye)");
        }
        Ok(())
    }
}

/// (the key, what is wrong with it).
type Broken = (&'static str, String);

fn validate_light(light: &Light) -> Result<(), Broken> {
    let broken = |key, what: &str| Err((key, what.to_string()));
    if !colour(light.intensity) {
        return broken("intensity", "must be finite and not negative");
    }
    if !finite(light.position) {
        return broken("position", "must be finite");
    }
    if light.kind != LightKind::Point
        && !(finite(light.direction) && light.direction.length() > 0.0)
    {
        return broken("direction", "must be finite and not the zero vector");
    }
    if !colour(light.attenuation) || light.attenuation == DVec3::ZERO {
        return broken(
            "attenuation",
            "[c, l, q] must be finite, not negative and not all zero",
        );
    }
    if light.kind == LightKind::Spot {
        if !(0.0..=90.0).contains(&light.cutoff_deg) {
            return broken("cutoff_deg", "must be between 0 and 90 degrees");
        }
        if !(light.inner_deg >= 0.0 && light.inner_deg <= light.cutoff_deg) {
            return broken("inner_deg", "must be between 0 and cutoff_deg");
        }
    }
    if !(light.exponent.is_finite() && light.exponent >= 0.0) {
        return broken("exponent", "must be finite and not negative");
    }
    Ok(())
}

fn validate_material(m: &Material) -> Result<(), Broken> {
    for (key, value) in [
        ("ka", m.ka),
        ("kd", m.kd),
        ("ks", m.ks),
        ("emission", m.emission),
        ("toon_colors", m.toon.dark),
        ("toon_colors", m.toon.light),
        ("highlight_color", m.toon.highlight),
    ] {
        if !colour(value) {
            return Err((key, "must be finite and not negative".into()));
        }
    }
    if !(m.shininess.is_finite() && m.shininess >= 0.0) {
        return Err(("shininess", "must be finite and not negative".into()));
    }
    if !(m.toon.threshold.is_finite() && m.toon.highlight_threshold.is_finite()) {
        return Err((
            "toon_threshold",
            "the toon thresholds must be finite".into(),
        ));
    }
    Ok(())
}

fn validate_object(object: &Object) -> Result<(), Broken> {
    let broken = |key, what: String| Err((key, what));
    validate_material(&object.material)
        .map_err(|(key, what)| (key, format!("material: {what}")))?;
    let t = &object.transform;
    if !(finite(t.translate) && finite(t.rotate_deg) && finite(t.scale)) {
        return broken("transform", "must be finite".into());
    }
    if t.scale.x * t.scale.y * t.scale.z == 0.0 {
        return broken(
            "transform.scale",
            "must not be zero on any axis (the object would be flat and its normals undefined)"
                .into(),
        );
    }
    let positive = |v: f64| v.is_finite() && v > 0.0;
    match &object.mesh {
        MeshSource::Sphere {
            segments,
            rings,
            radius,
        } if (*segments < 3 || *rings < 2 || !positive(*radius)) => {
            return broken(
                "mesh.sphere",
                "segments must be at least 3, rings at least 2, radius greater than 0".into(),
            );
        }
        MeshSource::Cube { size } | MeshSource::Plane { size } if !positive(*size) => {
            return broken("mesh", "size must be greater than 0".into());
        }
        MeshSource::Torus {
            major,
            minor,
            segments,
            sides,
        } if (!positive(*major) || !positive(*minor) || *segments < 3 || *sides < 3) => {
            return broken(
                "mesh.torus",
                "major and minor must be greater than 0, segments and sides at least 3".into(),
            );
        }
        MeshSource::Icosphere {
            subdivisions,
            radius,
        } if (*subdivisions > ICOSPHERE_MAX_SUBDIVISIONS || !positive(*radius)) => {
            return broken(
                "mesh.icosphere",
                format!(
                    "subdivisions must be at most {ICOSPHERE_MAX_SUBDIVISIONS}, radius greater than 0"
                ),
            );
        }
        MeshSource::Inline(mesh) => {
            mesh.validate()
                .map_err(|e| ("mesh", format!("the inline mesh: {e}")))?;
        }
        _ => {}
    }
    if let Normals::Computed(options) = &object.normals
        && let Some(crease) = options.crease_deg
        && !(0.0..=180.0).contains(&crease)
    {
        return broken("crease_deg", "must be between 0 and 180 degrees".into());
    }
    if let Some(outline) = &object.outline {
        if !(0.0..=64.0).contains(&outline.width_px) {
            return broken("outline.width_px", "must be between 0 and 64 pixels".into());
        }
        if !colour(outline.color) {
            return broken("outline.color", "must be finite and not negative".into());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Mesh;
    use crate::scene::MeshSource;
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
                "objects[0] (ball).shininess",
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
