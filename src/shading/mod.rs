//! The shading model of the notes: materials, lights, shading methods, and the f64 reference.
//!
//! Everything here is plain data in f64 and knows nothing of Vulkan or TOML. The GPU uniforms
//! ([`uniforms`]) and the CPU reference ([`reference`]) are both made from these types.

pub mod reference;
pub mod uniforms;

use glam::{DMat4, DVec3};

/// How many lights one scene may have: the size of the `lights` array in `shaders/interface.glsl`.
pub const MAX_LIGHTS: usize = 16;

/// Where the lighting equation is evaluated ("Applying Phong Model in two different ways").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ShadingMethod {
    /// Gouraud shading: the equation per vertex, shades interpolated (the vertex-lit pipeline).
    Gouraud,
    /// Phong shading: normals interpolated, the equation per fragment (the fragment-lit pipeline).
    Phong,
}

impl ShadingMethod {
    pub const ALL: [ShadingMethod; 2] = [ShadingMethod::Gouraud, ShadingMethod::Phong];

    /// The name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ShadingMethod::Gouraud => "gouraud",
            ShadingMethod::Phong => "phong",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Which cosine the specular term raises to the power n.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpecularModel {
    /// (R·V)^n, the notes' form.
    Phong,
    /// (N·H)^n with the half vector H = normalize(L + V).
    Blinn,
}

/// A material: the reflectance coefficients of the Phong model, per RGB channel (linear).
#[derive(Clone, Copy, Debug, PartialEq)]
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
}

impl Default for Material {
    /// The material of an object that names none: a neutral grey plastic.
    fn default() -> Self {
        Material {
            ka: DVec3::splat(0.1),
            kd: DVec3::splat(0.6),
            ks: DVec3::splat(0.3),
            emission: DVec3::ZERO,
            shininess: 32.0,
            specular: SpecularModel::Phong,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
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
            direction: view.transform_vector3(self.direction).normalize(),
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
