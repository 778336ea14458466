//! The shading model of the notes: materials, lights, shading methods, and the f64 reference.
//!
//! Everything here is plain data in f64 and knows nothing of Vulkan or TOML. The GPU uniforms
//! ([`uniforms`]) and the CPU reference ([`reference`](mod@reference)) are both made from these types.

pub mod features;
pub mod reference;
pub mod uniforms;
pub mod variant_key;

use glam::{DMat4, DVec3};

/// How many lights one scene may have: the size of the `lights` array in `shaders/interface.glsl`
/// (shared with the shaders).
pub const MAX_LIGHTS: usize = crate::shader_constants::MAX_LIGHTS;

/// Where the lighting equation is evaluated ("Applying Phong Model in two different ways").
/// Named in scene files and on the command line as [`ShadingMethod::name`] gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum ShadingMethod {
    /// Gouraud shading: the equation per vertex, shades interpolated (the vertex-lit pipeline).
    Gouraud,
    /// Phong shading: normals interpolated, the equation per fragment (the fragment-lit pipeline).
    Phong,
    /// "Vertex colors become vertex shades": the equation per vertex on the CPU (the f64
    /// reference), the shades uploaded as a vertex attribute and interpolated.
    VertexColors,
    /// Flat shading: one normal per triangle (its face normal), the equation evaluated once per
    /// triangle at its centroid, so each triangle has one shade.
    Flat,
    /// The notes' simple non-photorealistic rendering: two diffuse tones and a highlight.
    Toon,
    /// No lighting: k_d as a flat colour. The benchmarks' raster floor.
    Unlit,
}

impl ShadingMethod {
    pub const ALL: [ShadingMethod; 6] = [
        ShadingMethod::Gouraud,
        ShadingMethod::Phong,
        ShadingMethod::VertexColors,
        ShadingMethod::Flat,
        ShadingMethod::Toon,
        ShadingMethod::Unlit,
    ];

    /// The name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ShadingMethod::Gouraud => "gouraud",
            ShadingMethod::Phong => "phong",
            ShadingMethod::VertexColors => "vertex-colors",
            ShadingMethod::Flat => "flat",
            ShadingMethod::Toon => "toon",
            ShadingMethod::Unlit => "unlit",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Which cosine the specular term raises to the power n.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SpecularModel {
    /// (R·V)^n, the notes' form.
    Phong,
    /// (N·H)^n with the half vector H = normalize(L + V).
    Blinn,
}

/// A material: the reflectance coefficients of the Phong model, per RGB channel (linear).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Material {
    /// k_a, ambient reflectance.
    pub ka: DVec3,
    /// k_d, diffuse reflectance.
    pub kd: DVec3,
    /// k_s, specular reflectance.
    pub ks: DVec3,
    /// I_emit, light the surface emits.
    pub emission: DVec3,
    /// n, the shininess exponent.
    pub shininess: f64,
    pub specular: SpecularModel,
    /// The colours and steps of toon shading (used by `shading = "toon"` only).
    pub toon: Toon,
}

/// Toon shading's two diffuse tones and one highlight colour, and where they switch
/// (`shaders/toon.frag`): the highlight where the highlight amount Σ f_rad f_ang lum(I_l) (R·V)^n
/// exceeds `highlight_threshold`, else the light tone where the diffuse amount
/// Σ f_rad f_ang lum(I_l) max(N·L, 0) exceeds `threshold`, else the dark tone.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Toon {
    pub dark: DVec3,
    pub light: DVec3,
    pub highlight: DVec3,
    pub threshold: f64,
    pub highlight_threshold: f64,
}

impl Toon {
    /// The defaults for a material with diffuse colour `kd`: the light tone is k_d, the dark
    /// tone 40 % of it, a white highlight; steps at 0.4 (diffuse) and 0.6 (highlight).
    pub fn from_kd(kd: DVec3) -> Toon {
        Toon {
            dark: 0.4 * kd,
            light: kd,
            highlight: DVec3::ONE,
            threshold: 0.4,
            highlight_threshold: 0.6,
        }
    }
}

impl Default for Material {
    /// The material of an object that names none: a neutral grey plastic
    /// (`Preset::Plastic` with colour 1: k_a 0.1, k_d 0.6, k_s 0.3, n 32).
    fn default() -> Self {
        Preset::Plastic.material(DVec3::ONE)
    }
}

impl Material {
    /// The notes' parameter tips ("Parameter Choosing Tips") this material does not follow, in words.
    pub fn tip_violations(&self) -> Vec<String> {
        let mut tips = Vec::new();
        let sum = self.ka + self.kd + self.ks;
        if sum.max_element() > 1.0 {
            tips.push(format!(
                "k_a + k_d + k_s = [{:.3}, {:.3}, {:.3}] exceeds 1 (the notes: the sum is usually at most 1)",
                sum.x, sum.y, sum.z
            ));
        }
        if !(0.0..=100.0).contains(&self.shininess) {
            tips.push(format!(
                "shininess n = {} is outside [0, 100] (the notes: try n in [0, 100])",
                self.shininess
            ));
        }
        if self.ka.max_element() > AMBIENT_TIP_LIMIT {
            tips.push(format!(
                "k_a = [{:.3}, {:.3}, {:.3}] is far above 0.1 (the notes: use a small k_a, about 0.1)",
                self.ka.x, self.ka.y, self.ka.z
            ));
        }
        tips
    }
}

/// Above this k_a (in any channel) vkshade warns that k_a is "far above ~0.1".
pub const AMBIENT_TIP_LIMIT: f64 = 0.3;

/// A named material recipe, scaled by a base colour c (linear RGB, default white).
///
/// | preset | k_a | k_d | k_s | n | source of the numbers |
/// |---|---|---|---|---|---|
/// | `metal` | 0.1 c | 0.2 c | 0.5 c (tinted) | 90 | the notes' example: "Metal: n = 90, k_a = 0.1, k_d = 0.2, k_s = 0.5" |
/// | `plastic` | 0.1 c | 0.6 c | 0.3 (white) | 32 | vkshade's default, made to the notes' tips (k_a ≈ 0.1, k_a + k_d + k_s ≤ 1, n in [0, 100]) |
/// | `rubber` | 0.05 c | 0.5 c | 0.1 (white) | 10 | the rubber rows of the classic OpenGL material table (ambient 0.05, diffuse 0.5, shininess 0.078125 × 128 = 10), with k_s lowered from 0.7 to 0.1 to keep the sum ≤ 1 |
/// | `chalk` | 0.1 c | 0.9 c | 0 | 1 | a Lambertian (diffuse-only) surface, k_a + k_d = 1 |
///
/// A metal's highlight takes the metal's colour; a dielectric's (plastic, rubber) stays white.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    Metal,
    Plastic,
    Rubber,
    Chalk,
}

impl Preset {
    pub const ALL: [Preset; 4] = [
        Preset::Metal,
        Preset::Plastic,
        Preset::Rubber,
        Preset::Chalk,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Preset::Metal => "metal",
            Preset::Plastic => "plastic",
            Preset::Rubber => "rubber",
            Preset::Chalk => "chalk",
        }
    }

    /// The preset's material for base colour `color`.
    pub fn material(self, color: DVec3) -> Material {
        let (ka, kd, ks, shininess) = match self {
            Preset::Metal => (0.1 * color, 0.2 * color, 0.5 * color, 90.0),
            Preset::Plastic => (0.1 * color, 0.6 * color, DVec3::splat(0.3), 32.0),
            Preset::Rubber => (0.05 * color, 0.5 * color, DVec3::splat(0.1), 10.0),
            Preset::Chalk => (0.1 * color, 0.9 * color, DVec3::ZERO, 1.0),
        };
        Material {
            ka,
            kd,
            ks,
            emission: DVec3::ZERO,
            shininess,
            specular: SpecularModel::Phong,
            toon: Toon::from_kd(kd),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LightKind {
    /// Infinitely far away: one direction everywhere, no attenuation.
    Directional,
    /// A point that shines in every direction.
    Point,
    /// A point that shines into a cone.
    Spot,
}

impl LightKind {
    pub fn name(self) -> &'static str {
        match self {
            LightKind::Directional => "directional",
            LightKind::Point => "point",
            LightKind::Spot => "spot",
        }
    }
}

/// A light in world space, as the scene file describes it.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Light {
    pub kind: LightKind,
    /// Where a point or spot light is (world space).
    pub position: DVec3,
    /// The unit direction the light travels (directional and spot lights).
    pub direction: DVec3,
    /// I_l, per RGB channel.
    pub intensity: DVec3,
    /// (c, l, q) of the radial attenuation 1 / (c + l·d + q·d²).
    pub attenuation: DVec3,
    /// Half-angle of a spot light's cone, in degrees.
    pub cutoff_deg: f64,
    /// Where a spot light's soft edge begins, in degrees (equal to `cutoff_deg`: a hard edge).
    pub inner_deg: f64,
    /// The spot exponent of max(−L·D, 0)^exponent.
    pub exponent: f64,
}

impl Light {
    /// A light with the defaults of the scene format: white, no attenuation, a 30° hard-edged cone.
    pub fn new(kind: LightKind) -> Self {
        Light {
            kind,
            position: DVec3::ZERO,
            direction: DVec3::NEG_Z,
            intensity: DVec3::ONE,
            attenuation: DVec3::new(1.0, 0.0, 0.0),
            cutoff_deg: 30.0,
            inner_deg: 30.0,
            exponent: 0.0,
        }
    }

    /// The light as the shaders see it: in view space, with cosines instead of angles.
    pub fn to_view(&self, view: &DMat4) -> ViewLight {
        ViewLight {
            kind: self.kind,
            position: view.transform_point3(self.position),
            // Normalized without overflow (a direction built in code need not be a unit one).
            direction: crate::numbers::unit(view.transform_vector3(self.direction))
                .unwrap_or(DVec3::NEG_Z),
            intensity: self.intensity,
            attenuation: self.attenuation,
            cos_cutoff: self.cutoff_deg.to_radians().cos(),
            cos_inner: self.inner_deg.to_radians().cos(),
            exponent: self.exponent,
        }
    }
}

/// A light in view space: exactly what the `Light` struct of `shaders/interface.glsl` holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewLight {
    pub kind: LightKind,
    pub position: DVec3,
    pub direction: DVec3,
    pub intensity: DVec3,
    pub attenuation: DVec3,
    pub cos_cutoff: f64,
    pub cos_inner: f64,
    pub exponent: f64,
}
