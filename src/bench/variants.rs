//! The smallest shader variant against the uber shader.

use crate::render::{RenderError, RenderOptions, Renderer, TargetFormat};
use crate::scene::{MeshSource, Scene};
use crate::shading::ShadingMethod;

use super::{BenchSettings, time_interleaved};

/// One row of the variant benchmark.
#[derive(Clone, Debug, serde::Serialize)]
pub struct VariantRow {
    pub scene: &'static str,
    pub triangles: usize,
    pub specialized_ms: f64,
    pub all_effects_ms: f64,
    /// `specialized_ms / all_effects_ms`.
    pub ratio: f64,
}

/// The two scenes of the variant benchmark: (a) one directional light, no attenuation, no
/// emission; (b) two point lights with distance attenuation, no spot, no emission. Plastic
/// sphere, Phong shading (fragment-lit).
pub fn variant_scenes(settings: &BenchSettings) -> Vec<(&'static str, Scene)> {
    let base = "[[objects]]\nmesh = { sphere = {} }\nshading = \"phong\"\n";
    let a = format!("[[lights]]\nkind = \"directional\"\ndirection = [-1.0, -1.0, -1.0]\n{base}");
    let b = format!(
        "[[lights]]\nkind = \"point\"\nposition = [2.0, 2.0, 3.0]\nattenuation = [1.0, 0.1, 0.02]\n\
         [[lights]]\nkind = \"point\"\nposition = [-2.0, 1.0, 2.0]\nintensity = [0.5, 0.5, 0.8]\nattenuation = [1.0, 0.0, 0.1]\n{base}"
    );
    [
        ("(a) 1 directional light", a),
        ("(b) 2 point lights, attenuation", b),
    ]
    .into_iter()
    .map(|(name, text)| {
        let mut scene =
            Scene::from_toml(&text, "bench.toml").expect("the benchmark scenes are valid");
        scene.override_with(
            Some(ShadingMethod::Phong),
            Some(settings.size),
            Some(settings.size),
        );
        scene.objects[0].mesh = MeshSource::Sphere {
            segments: settings.segments,
            rings: settings.segments / 2,
            radius: 1.0,
        };
        (name, scene)
    })
    .collect()
}

/// Specialized variants against the uber shader (`--all-effects`) on the scenes of
/// [`variant_scenes`], colour into an 8-bit target as `vkshade render` does for PNG.
pub fn variants(
    renderer: &mut Renderer,
    settings: &BenchSettings,
) -> Result<Vec<VariantRow>, RenderError> {
    let specialized = RenderOptions::new(TargetFormat::Srgb8);
    let uber = specialized.with_all_effects(true);
    let mut rows = Vec::new();
    for (name, scene) in variant_scenes(settings) {
        let times = time_interleaved(renderer, &scene, &[specialized, uber], settings)?;
        rows.push(VariantRow {
            scene: name,
            triangles: scene.objects[0].mesh.build().triangle_count(),
            specialized_ms: times[0],
            all_effects_ms: times[1],
            ratio: times[0] / times[1],
        });
    }
    Ok(rows)
}
