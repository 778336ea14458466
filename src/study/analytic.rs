//! The ground truth for a sphere: per pixel centre, the exact ray–sphere hit, the exact normal
//! and the f64 lighting equation ([`reference::phong_terms_seen_from`]), with no triangles at
//! all. Every tessellated render of the sphere is measured against it (`vkshade study`).

use glam::DVec3;
use rayon::prelude::*;

use crate::scene::{Camera, MeshSource, Normals, Scene};
use crate::shading::reference;
use crate::shading::{Material, ViewLight};

/// Why a scene has no analytic image.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct NotASphere(pub String);

/// The exact sphere of a one-sphere scene, in view space, with what lights it.
#[derive(Clone, Debug)]
pub struct AnalyticSphere {
    /// The centre, in view space.
    pub centre: DVec3,
    pub radius: f64,
    pub material: Material,
    pub ambient: DVec3,
    pub lights: Vec<ViewLight>,
    pub camera: Camera,
}

/// The nearest `t ≥ 0` with `|origin + t·dir − centre| = radius`, for a unit `dir`; `None` when
/// the ray misses (or the sphere lies behind the origin).
pub fn ray_sphere(origin: DVec3, dir: DVec3, centre: DVec3, radius: f64) -> Option<f64> {
    let oc = origin - centre;
    let b = dir.dot(oc);
    let disc = b * b - (oc.length_squared() - radius * radius);
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt();
    let (near, far) = (-b - root, -b + root);
    if near >= 0.0 {
        Some(near)
    } else if far >= 0.0 {
        Some(far)
    } else {
        None
    }
}

impl AnalyticSphere {
    /// The sphere of `scene`: exactly one object, a `sphere` mesh with its own normals, scaled
    /// uniformly, wholly between the near and far planes. Anything else is refused with a
    /// sentence saying why.
    pub fn from_scene(scene: &Scene) -> Result<AnalyticSphere, NotASphere> {
        let refuse = |why: String| Err(NotASphere(why));
        let [object] = scene.objects.as_slice() else {
            return refuse(format!(
                "the analytic reference needs a scene of exactly one sphere object (this one has {} objects)",
                scene.objects.len()
            ));
        };
        let MeshSource::Sphere { radius, .. } = object.mesh else {
            return refuse(format!(
                "object \"{}\": the analytic reference needs a `sphere` mesh",
                object.name
            ));
        };
        if object.normals != Normals::File {
            return refuse(format!(
                "object \"{}\": the analytic reference needs the sphere's own normals (remove `normals`)",
                object.name
            ));
        }
        let s = object.transform.scale;
        let uniform =
            (s.x - s.y).abs() <= 1e-12 * s.x.abs() && (s.x - s.z).abs() <= 1e-12 * s.x.abs();
        if !uniform || s.x == 0.0 {
            return refuse(format!(
                "object \"{}\": the analytic reference needs a uniform non-zero scale (it has [{}, {}, {}])",
                object.name, s.x, s.y, s.z
            ));
        }
        let view = scene.camera.view();
        let model_view = view * object.transform.matrix();
        let centre = model_view.transform_point3(DVec3::ZERO);
        let radius = radius * s.x.abs();
        let (near, far) = (scene.camera.near, scene.camera.far);
        if -centre.z - radius <= near || -centre.z + radius >= far {
            return refuse(format!(
                "object \"{}\": the sphere must lie wholly between the camera's near ({near}) and far ({far}) planes",
                object.name
            ));
        }
        Ok(AnalyticSphere {
            centre,
            radius,
            material: object.material,
            ambient: scene.ambient,
            lights: scene.lights.iter().map(|l| l.to_view(&view)).collect(),
            camera: scene.camera,
        })
    }

    /// The exact colour seen through the centre of pixel (px, py) of a `width` × `height`
    /// image, or `None` where the ray misses the sphere.
    pub fn pixel(&self, px: u32, py: u32, width: u32, height: u32) -> Option<DVec3> {
        let (origin, dir) = self.camera.ray(px, py, width, height);
        let t = ray_sphere(origin, dir, self.centre, self.radius)?;
        let p = origin + t * dir;
        let n = (p - self.centre) / self.radius;
        let v = if self.camera.is_orthographic() {
            DVec3::Z
        } else {
            (-p).normalize()
        };
        let terms =
            reference::phong_terms_seen_from(&self.material, self.ambient, &self.lights, p, n, v);
        Some(terms.total())
    }

    /// Every pixel of a `width` × `height` image, row-major, row 0 at the top (in parallel).
    pub fn image(&self, width: u32, height: u32) -> AnalyticImage {
        let pixels = (0..width as usize * height as usize)
            .into_par_iter()
            .map(|i| self.pixel(i as u32 % width, i as u32 / width, width, height))
            .collect();
        AnalyticImage {
            width,
            height,
            pixels,
        }
    }
}

/// An analytic image: the exact linear colour per pixel, `None` where the sphere does not cover it.
#[derive(Clone, Debug, PartialEq)]
pub struct AnalyticImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<Option<DVec3>>,
}

impl AnalyticImage {
    /// As a float image, `background` where nothing covers a pixel (alpha 0 there, 1 elsewhere).
    pub fn to_float(&self, background: DVec3) -> crate::image::FloatImage {
        crate::image::FloatImage {
            width: self.width,
            height: self.height,
            pixels: self
                .pixels
                .iter()
                .map(|p| match p {
                    Some(c) => c.as_vec3().extend(1.0).to_array(),
                    None => background.as_vec3().extend(0.0).to_array(),
                })
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(text: &str) -> Scene {
        Scene::from_toml(text, "test.toml").expect("valid scene")
    }

    #[test]
    fn ray_sphere_hits_misses_and_starts_inside() {
        let c = DVec3::new(0.0, 0.0, -3.0);
        assert_eq!(ray_sphere(DVec3::ZERO, DVec3::NEG_Z, c, 1.0), Some(2.0));
        assert_eq!(ray_sphere(DVec3::ZERO, DVec3::Z, c, 1.0), None);
        assert_eq!(ray_sphere(DVec3::ZERO, DVec3::X, c, 1.0), None);
        assert_eq!(ray_sphere(c, DVec3::X, c, 1.0), Some(1.0));
        // Grazing: the tangent ray touches once.
        let t = ray_sphere(DVec3::new(1.0, 0.0, 0.0), DVec3::NEG_Z, c, 1.0);
        assert_eq!(t, Some(3.0));
    }

    /// One pixel worked by hand: a 2 × 2 orthographic image of a unit sphere at the origin, the
    /// eye at z = 3, `ortho_height` 2. Pixel (1, 0)'s centre is at NDC (0.5, −0.5), so its ray
    /// starts at view-space (0.5, 0.5, −near) and runs along −z. It meets the sphere (centre
    /// (0, 0, −3) in view space) at z = −3 + √(1 − 0.5) = −3 + √0.5, with normal (0.5, 0.5, √0.5).
    /// One directional light along −z (L = +z): N·L = √0.5; V = +z so R·V = 2(N·L)² − 1 = 0.
    /// I = k_a I_a + k_d (N·L) = 0.1·0.2 + 0.6·√0.5 for the grey plastic default.
    #[test]
    fn a_hand_computed_pixel() {
        let scene = scene(
            "[image]\nwidth = 2\nheight = 2\n\
             [camera]\nprojection = \"orthographic\"\northo_height = 2.0\n\
             [ambient]\nintensity = [0.2, 0.2, 0.2]\n\
             [[lights]]\nkind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\n\
             [[objects]]\nmesh = { sphere = {} }\n",
        );
        let sphere = AnalyticSphere::from_scene(&scene).expect("a sphere scene");
        let c = sphere.pixel(1, 0, 2, 2).expect("the ray hits");
        let expected = 0.1 * 0.2 + 0.6 * 0.5f64.sqrt();
        for k in 0..3 {
            assert!((c[k] - expected).abs() < 1e-12, "{c} against {expected}");
        }
        // Perspective, the centre pixel of a 1 × 1 image: the ray along −z meets the sphere at
        // (0, 0, −2), N = V = L = +z, so R·V = 1: I = 0.02 + 0.6 + 0.3.
        let scene = scene_with_perspective();
        let sphere = AnalyticSphere::from_scene(&scene).expect("a sphere scene");
        let c = sphere.pixel(0, 0, 1, 1).expect("the ray hits");
        assert!((c.x - 0.92).abs() < 1e-12, "{c}");
        let image = sphere.image(1, 1);
        assert_eq!(image.pixels, vec![Some(c)]);
    }

    fn scene_with_perspective() -> Scene {
        scene(
            "[ambient]\nintensity = [0.2, 0.2, 0.2]\n\
             [[lights]]\nkind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\n\
             [[objects]]\nmesh = { sphere = {} }\n",
        )
    }

    #[test]
    fn transform_moves_and_scales_the_sphere() {
        let mut scene = scene_with_perspective();
        scene.objects[0].transform.translate = DVec3::new(0.5, 0.0, -1.0);
        scene.objects[0].transform.scale = DVec3::splat(2.0);
        let sphere = AnalyticSphere::from_scene(&scene).expect("a sphere scene");
        assert!((sphere.centre - DVec3::new(0.5, 0.0, -4.0)).length() < 1e-12);
        assert_eq!(sphere.radius, 2.0);
    }

    #[test]
    fn other_scenes_are_refused_with_a_reason() {
        let mut scene = scene_with_perspective();
        scene.objects[0].transform.scale = DVec3::new(1.0, 2.0, 1.0);
        let e = AnalyticSphere::from_scene(&scene).unwrap_err();
        assert!(e.0.contains("uniform"), "{e}");

        let mut scene = scene_with_perspective();
        scene.objects[0].mesh = MeshSource::Cube { size: 1.0 };
        let e = AnalyticSphere::from_scene(&scene).unwrap_err();
        assert!(e.0.contains("sphere"), "{e}");

        let mut scene = scene_with_perspective();
        scene.objects.push(scene.objects[0].clone());
        let e = AnalyticSphere::from_scene(&scene).unwrap_err();
        assert!(e.0.contains("exactly one"), "{e}");

        let mut scene = scene_with_perspective();
        scene.camera.eye = DVec3::new(0.0, 0.0, 0.5);
        let e = AnalyticSphere::from_scene(&scene).unwrap_err();
        assert!(e.0.contains("near"), "{e}");
    }
}
